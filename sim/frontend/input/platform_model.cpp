#include "frontend/input/platform_model.hpp"

#include "common/reference_core.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace gisim {

namespace {

constexpr const char* kHostNameCharacters = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-";

// Costs that every platform carries: the software side of a message and of an element.
const ParameterSpec kCostSpecs[] = {
    // SimGrid parses smpi/send-is-detached-thresh as an int: a larger value aborts the run.
    {"eager_threshold", "B", 0.0, 2147483647.0,
     "sends up to this size return at once (eager / socket buffers); larger ones wait for the receiver"},
    {"master_message_overhead", "s", 0.0, 1.0, "CPU time of the master per message sent or received (MPI + TCP stack)"},
    {"slave_message_overhead", "s", 0.0, 1.0, "the same on a slave"},
    {"master_element_cost", "s", 0.0, 1.0, "master CPU time per photon or hit packed, unpacked or re-binned"},
    {"slave_element_cost", "s", 0.0, 1.0, "slave CPU time per element packed or unpacked"},
};

std::vector<ParameterSpec> with_costs(std::vector<ParameterSpec> specs) {
  specs.insert(specs.end(), std::begin(kCostSpecs), std::end(kCostSpecs));
  return specs;
}

const std::vector<ParameterSpec> kVmHostSpecs = {
    {"physical_cores", "cores", 1, 1024, "cores of the physical host, shared by all VMs"},
    {"core_speed", "x reference core", 1e-3, 1e3, "speed of one core (the reference core does 1 Gflop/s)"},
    {"max_vms", "virtual machines", 2, 65536, "VMs the host can hold, master included"},
    {"bridge_bandwidth", "B/s", 1e3, 1e12,
     "the virtual bridge (the host's loopback link), shared by every concurrent flow"},
    {"bridge_latency", "s", 0.0, 1.0, "latency of the virtual bridge"},
};
const std::vector<ParameterSpec> kSwitchedClusterSpecs = {
    {"nic_bandwidth", "B/s", 1e3, 1e12, "each host's full-duplex link to the switch"},
    {"nic_latency", "s", 0.0, 1.0, "latency of that link"},
    {"switch_bandwidth", "B/s", 1e3, 1e14, "the switch fabric"},
    {"switch_latency", "s", 0.0, 1.0, "latency of the switch fabric"},
};

const std::vector<ParameterSpec> kFatTreeClusterSpecs = {
    {"link_bandwidth", "B/s", 1e3, 1e14, "every link of the fat tree, node to switch and switch to switch"},
    {"link_latency", "s", 0.0, 1.0, "latency of one such link"},
    {"switch_ports", "ports", 4, 1024, "ports per switch (even): half down, half up below the top level"},
};

// The optional "oversubscription" block. A busy-polling rank that has a core to itself costs the
// others nothing and sees a message within microseconds, so the slice only applies where a host
// holds more of a cell's ranks than cores (sim/rank/host_sharing.hpp decides per cell).
constexpr ParameterSpec kPollSliceSpec = {
    "poll_slice", "s", 0.0, 0.1,
    "on a machine holding more of a cell's ranks than cores, a rank blocked in MPI busy-polls (as MPICH does) in "
    "slices of this much CPU (an OS time slice): it takes a core share from busy ranks and sees a message at the end "
    "of a slice; 0: blocked ranks hold no core"};
const std::vector<ParameterSpec> kOversubscriptionClusterSpecs = {
    {"cores_per_host", "cores", 1, 1024, "cores of each machine, shared by the ranks placed on it"},
    {"ranks_per_host", "ranks", 1, 65536,
     "ranks placed on one machine, consecutive ranks from the master on (homogeneous `nodes` only; ranks on one "
     "machine talk through its loopback, which gets the NIC-switch-NIC path's latency and the NIC's bandwidth)"},
    kPollSliceSpec,
};
const std::vector<ParameterSpec> kOversubscriptionVmSpecs = {kPollSliceSpec};
// Optional in a cluster's block: the kernel's tick, measured, never fitted (host_sharing.hpp).
constexpr ParameterSpec kSchedulerTickSpec = {
    "scheduler_tick", "s", 0.0, 0.1,
    "optional; > 0 instead of a poll slice (`poll_slice` then 0): on a machine holding more of a cell's ranks than "
    "cores, the i-th rank sits on core i mod cores and each core runs its ranks in turn, one tick each (a "
    "non-preemptive kernel switches only at its tick); a rank computes and sees messages only in its own ticks"};

std::string number(double x) {
  std::ostringstream s;
  s << std::setprecision(12) << x;
  return s.str();
}

std::vector<SizeFactor> read_size_factors(const JsonObjectReader& block, const std::string& key, double lo) {
  std::vector<SizeFactor> out;
  for (const auto& e : block.object_list(key)) {
    SizeFactor f;
    f.from_bytes = e.integer("from_bytes", 0, std::int64_t(1) << 40);
    f.factor = e.number("factor", lo, 1e6);
    e.finish();
    if (!out.empty() && f.from_bytes <= out.back().from_bytes)
      block.fail(key, "entries must have strictly increasing from_bytes");
    out.push_back(f);
  }
  if (out.empty()) block.fail(key, "needs at least one {\"from_bytes\", \"factor\"} entry");
  return out;
}

MessageSizeFactors read_message_size_factors(const JsonObjectReader& block) {
  MessageSizeFactors f;
  // A latency factor of 0 would zero SimGrid's TCP window bound (gamma / latency).
  f.latency = read_size_factors(block, "latency", 1e-6);
  f.bandwidth = read_size_factors(block, "bandwidth", 1e-6);
  f.origin = block.string("origin");
  if (f.origin.empty()) block.fail("origin", "must say where the factors come from");
  block.finish();
  return f;
}

nlohmann::ordered_json size_factors_json(const std::vector<SizeFactor>& factors) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const auto& f : factors) j.push_back({{"from_bytes", f.from_bytes}, {"factor", f.factor}});
  return j;
}

// A cluster host's core count, written only when it is not SimGrid's default of one.
std::string core_attribute(const PlatformModel& m) {
  return m.cores_per_host() == 1 ? "" : " core=\"" + std::to_string(m.cores_per_host()) + "\"";
}

}  // namespace

std::string simgrid_factor_string(const std::vector<SizeFactor>& factors) {
  // SimGrid 3.32 applies an entry's factor from 15 bytes below the bound written (measured with
  // the SMPI ping-pong: bound 1000 -> 985 B and up, 5000 -> 4985, 100000 -> 99985), so the bound
  // written is 15 above the first size meant (tests/sim/test_network_calibration.cpp checks it).
  constexpr std::int64_t kSimgridBoundOffset = 15;
  std::string out;
  for (const auto& f : factors)
    out += (out.empty() ? "" : ";") + std::to_string(f.from_bytes == 0 ? 0 : f.from_bytes + kSimgridBoundOffset) + ":" +
           number(f.factor);
  return out;
}

const std::vector<ParameterSpec>& parameter_specs(const std::string& kind) {
  static const std::vector<ParameterSpec> vm = with_costs(kVmHostSpecs);
  static const std::vector<ParameterSpec> cluster = with_costs(kSwitchedClusterSpecs);
  static const std::vector<ParameterSpec> fat_tree = with_costs(kFatTreeClusterSpecs);
  static const std::vector<ParameterSpec> none;
  if (kind == "vm_host") return vm;
  if (kind == "switched_cluster") return cluster;
  if (kind == "fat_tree_cluster") return fat_tree;
  return none;
}

const std::vector<ParameterSpec>& cost_parameter_specs() {
  static const std::vector<ParameterSpec> costs(std::begin(kCostSpecs), std::end(kCostSpecs));
  return costs;
}

const std::vector<ParameterSpec>& kind_parameter_specs(const std::string& kind) {
  static const std::vector<ParameterSpec> none;
  if (kind == "vm_host") return kVmHostSpecs;
  if (kind == "switched_cluster") return kSwitchedClusterSpecs;
  if (kind == "fat_tree_cluster") return kFatTreeClusterSpecs;
  return none;
}

const std::vector<ParameterSpec>& oversubscription_parameter_specs(const std::string& kind) {
  static const std::vector<ParameterSpec> none;
  if (kind == "vm_host") return kOversubscriptionVmSpecs;
  if (kind == "switched_cluster" || kind == "fat_tree_cluster") return kOversubscriptionClusterSpecs;
  return none;
}

const std::vector<ParameterSpec>& oversubscription_optional_specs(const std::string& kind) {
  static const std::vector<ParameterSpec> none, cluster = {kSchedulerTickSpec};
  return kind == "switched_cluster" || kind == "fat_tree_cluster" ? cluster : none;
}

std::vector<ParameterSpec> oversubscription_specs_of(const std::string& kind,
                                                     const std::function<bool(const char*)>& given) {
  std::vector<ParameterSpec> specs = oversubscription_parameter_specs(kind);
  for (const auto& o : oversubscription_optional_specs(kind))
    if (given(o.name)) specs.push_back(o);
  return specs;
}

int PlatformModel::cores_per_host() const {
  if (kind == "vm_host") return int(value("physical_cores"));
  return has_oversubscription ? int(value("cores_per_host")) : 1;
}

int PlatformModel::ranks_per_host() const {
  return has_oversubscription && kind != "vm_host" ? int(value("ranks_per_host")) : 1;
}

int PlatformModel::max_slaves() const {
  if (kind == "vm_host") return int(value("max_vms")) - 1;
  return homogeneous_slaves > 0 ? homogeneous_slaves : int(hosts.size()) - 1;
}

std::string FatTreeShape::topo_parameters() const {
  std::ostringstream s;
  s << levels << ";";
  for (std::size_t i = 0; i < down.size(); ++i) s << (i ? "," : "") << down[i];
  s << ";";
  for (std::size_t i = 0; i < up.size(); ++i) s << (i ? "," : "") << up[i];
  s << ";";
  for (int i = 0; i < levels; ++i) s << (i ? "," : "") << 1;
  return s.str();
}

FatTreeShape fat_tree_shape(long long hosts, int ports) {
  if (hosts < 1 || ports < 4 || ports % 2 != 0)
    throw std::invalid_argument("fat_tree_shape: needs hosts >= 1 and an even port count >= 4");
  const long long half = ports / 2;
  FatTreeShape t;
  // Below the top level each switch spends half its ports down and half up; the top level has no
  // uplinks, so it may use all its ports down.
  long long below = 1;  // nodes under one switch of the level below the top
  t.levels = 1;
  while (below * ports < hosts) {
    below *= half;
    ++t.levels;
  }
  for (int level = 0; level + 1 < t.levels; ++level) t.down.push_back(int(half));
  t.down.push_back(int((hosts + below - 1) / below));
  t.up.push_back(1);
  for (int level = 1; level < t.levels; ++level) t.up.push_back(int(half));
  t.nodes = below * t.down.back();
  return t;
}

HostCosts PlatformModel::host_costs() const {
  HostCosts c;
  c.master_message_s = value("master_message_overhead");
  c.slave_message_s = value("slave_message_overhead");
  c.master_element_s = value("master_element_cost");
  c.slave_element_s = value("slave_element_cost");
  c.poll_slice_s = has_oversubscription ? value("poll_slice") : 0.0;
  c.scheduler_tick_s = has_oversubscription && parameters.count("scheduler_tick") ? value("scheduler_tick") : 0.0;
  c.train_gaps = train_gaps;
  c.token_bucket = token_bucket;
  return c;
}

PlatformModel load_platform_model(const std::string& path) {
  const nlohmann::json doc = load_json_file(path);
  JsonObjectReader root(doc, path, "");
  PlatformModel m;
  m.file = path;
  m.kind = root.choice("kind", {"vm_host", "switched_cluster", "fat_tree_cluster"});
  m.description = root.string_or("description", "");
  m.parameters = read_documented_parameters(root.object("parameters"), parameter_specs(m.kind));
  if (m.kind == "fat_tree_cluster") {
    const double ports = m.value("switch_ports");
    if (ports != double(2 * int(ports / 2)))
      root.fail("parameters.switch_ports.value",
                "must be an even whole number of ports (half down, half up); allowed [4, 1024]");
  }
  if (m.kind == "fat_tree_cluster" && !root.has("nodes"))
    root.fail("nodes", "a fat_tree_cluster needs \"nodes\": {\"count\": SLAVES, \"speed\": s}");
  if (m.kind == "switched_cluster" || m.kind == "fat_tree_cluster") {
    if (root.has("hosts") == root.has("nodes"))
      root.fail("hosts", "give exactly one of \"hosts\" (a list, master first) or \"nodes\" (a homogeneous count)");
    if (root.has("hosts")) {
      for (const auto& h : root.object_list("hosts")) {
        PlatformHost host;
        host.name = h.string("name");
        // The name goes into the generated XML and the hostfile ("name:slots"): plain characters only.
        if (host.name.empty() || host.name.size() > 64 ||
            host.name.find_first_not_of(kHostNameCharacters) != std::string::npos || host.name[0] == '-')
          h.fail("name", "\"" + host.name.substr(0, 64) +
                             "\" is not allowed; use 1 to 64 letters, digits, '.', '_' and '-' (not first)");
        for (const auto& other : m.hosts)
          if (other.name == host.name)
            h.fail("name", "duplicate host name \"" + host.name + "\"; allowed: each name once");
        host.speed = h.number("speed", 1e-3, 1e3);
        h.string_or("origin", "");
        h.finish();
        m.hosts.push_back(host);
      }
      if (m.hosts.size() < 2) root.fail("hosts", "needs at least 2 hosts (a master and one slave)");
    } else {
      const auto nodes = root.object("nodes");
      // `count` is the number of slave machines; the master's machine comes on top.
      m.homogeneous_slaves = int(nodes.integer("count", 1, 1 << 20));
      m.homogeneous_speed = nodes.number("speed", 1e-3, 1e3);
      m.nodes_origin = nodes.string_or("origin", "");
      nodes.finish();
    }
  }
  if (const auto factors = root.optional_object("message_size_factors"))
    m.size_factors = read_message_size_factors(*factors);
  if (const auto trains = root.optional_object("message_trains")) {
    m.train_gaps = read_train_gaps(*trains);
    m.train_gaps_origin = trains->string("origin");
    if (m.train_gaps_origin.empty()) trains->fail("origin", "must say where the gaps come from");
    trains->finish();
  }
  if (const auto bucket = root.optional_object("token_bucket")) {
    m.token_bucket = read_token_bucket(*bucket);
    m.token_bucket_origin = bucket->string("origin");
    if (m.token_bucket_origin.empty()) bucket->fail("origin", "must say where the shaper's figures come from");
    bucket->finish();
  }
  if (const auto block = root.optional_object("oversubscription")) {
    const auto specs = oversubscription_specs_of(m.kind, [&](const char* name) { return block->has(name); });
    for (auto& [name, p] : read_documented_parameters(*block, specs)) m.parameters[name] = p;
    m.has_oversubscription = true;
    if (m.host_costs().scheduler_tick_s > 0 && m.value("poll_slice") > 0)
      root.fail(
          "oversubscription.poll_slice.value",
          "must be 0 where scheduler_tick is above 0 (a waiting rank's cost is then its host's ticks); allowed: 0");
    for (const char* whole : {"cores_per_host", "ranks_per_host"})
      if (m.parameters.count(whole) && m.value(whole) != double(int(m.value(whole))))
        root.fail(std::string("oversubscription.") + whole + ".value", "must be a whole number");
    if (m.ranks_per_host() > 1 && (m.kind != "switched_cluster" || m.homogeneous_slaves == 0))
      root.fail(
          "oversubscription.ranks_per_host.value",
          "more than 1 rank per host needs a switched_cluster with a homogeneous \"nodes\" block; allowed here: 1");
  }
  root.finish();
  return m;
}

void save_platform_model(const PlatformModel& m, const std::string& path) {
  nlohmann::ordered_json j;
  j["kind"] = m.kind;
  j["description"] = m.description;
  j["parameters"] = documented_parameters_json(m.parameters, parameter_specs(m.kind));
  if (m.kind == "switched_cluster" || m.kind == "fat_tree_cluster") {
    if (m.homogeneous_slaves > 0) {
      j["nodes"] = {{"count", m.homogeneous_slaves}, {"speed", m.homogeneous_speed}};
      if (!m.nodes_origin.empty()) j["nodes"]["origin"] = m.nodes_origin;
    } else {
      for (const auto& h : m.hosts) j["hosts"].push_back({{"name", h.name}, {"speed", h.speed}});
    }
  }
  if (m.has_oversubscription)
    j["oversubscription"] = documented_parameters_json(
        m.parameters,
        oversubscription_specs_of(m.kind, [&](const char* name) { return m.parameters.count(name) > 0; }));
  if (!m.size_factors.empty())
    j["message_size_factors"] = {{"latency", size_factors_json(m.size_factors.latency)},
                                 {"bandwidth", size_factors_json(m.size_factors.bandwidth)},
                                 {"origin", m.size_factors.origin}};
  if (!m.train_gaps.empty()) {
    j["message_trains"] = train_gaps_json(m.train_gaps);
    j["message_trains"]["origin"] = m.train_gaps_origin;
  }
  if (!m.token_bucket.empty()) {
    j["token_bucket"] = token_bucket_json(m.token_bucket);
    j["token_bucket"]["origin"] = m.token_bucket_origin;
  }
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    out << j.dump(2) << "\n";
    if (!out) throw InputError(partial + ": cannot write platform model");
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) throw InputError(path + ": cannot rename into place");
}

namespace {

// One line per rank: smpirun starts a Python interpreter to unroll "host:count" lines, which cost
// more wall time than a small simulation.
void write_host_lines(std::ostream& hostfile, const std::string& host, int ranks) {
  for (int r = 0; r < ranks; ++r) hostfile << host << "\n";
}

}  // namespace

GeneratedPlatform generate_simgrid_platform(const PlatformModel& m, int slaves, const std::string& directory) {
  GeneratedPlatform g;
  g.xml_path = directory + "/platform.xml";
  g.hostfile_path = directory + "/hostfile";
  std::ofstream xml(g.xml_path);
  std::ofstream hostfile(g.hostfile_path);
  xml << "<?xml version='1.0'?>\n<!DOCTYPE platform SYSTEM \"https://simgrid.org/simgrid.dtd\">\n"
      << "<!-- generated by gisim from " << m.file << "; edit that file, not this one -->\n"
      << "<platform version=\"4.1\">\n";
  const double ref = kReferenceCoreFlops;
  if (m.kind == "vm_host") {
    // One physical host whose cores all VMs share; the virtual bridge is its loopback link,
    // shared by all concurrent flows.
    xml << "  <zone id=\"machine_alpha\" routing=\"Full\">\n"
        << "    <host id=\"alpha\" speed=\"" << number(ref * m.value("core_speed")) << "f\" core=\""
        << int(m.value("physical_cores")) << "\"/>\n"
        << "    <link id=\"virtual_bridge\" bandwidth=\"" << number(m.value("bridge_bandwidth")) << "Bps\" latency=\""
        << number(m.value("bridge_latency")) << "s\" sharing_policy=\"SHARED\"/>\n"
        << "    <route src=\"alpha\" dst=\"alpha\" symmetrical=\"NO\"><link_ctn id=\"virtual_bridge\"/></route>\n"
        << "  </zone>\n";
    write_host_lines(hostfile, "alpha", slaves + 1);
  } else if (m.kind == "fat_tree_cluster") {
    // node-0 runs the master, node-1..node-N the slaves; any spare nodes the tree's shape needs stay idle.
    const FatTreeShape tree = fat_tree_shape(slaves + 1, int(m.value("switch_ports")));
    xml << "  <cluster id=\"fat_tree\" prefix=\"node-\" suffix=\"\" radical=\"0-" << (tree.nodes - 1) << "\" speed=\""
        << number(ref * m.homogeneous_speed) << "f\"" << core_attribute(m) << " bw=\""
        << number(m.value("link_bandwidth")) << "Bps\" lat=\"" << number(m.value("link_latency"))
        << "s\" topology=\"FAT_TREE\" topo_parameters=\"" << tree.topo_parameters()
        << "\" sharing_policy=\"SPLITDUPLEX\"/>\n";
    for (int i = 0; i <= slaves; ++i) hostfile << "node-" << i << "\n";
  } else if (m.homogeneous_slaves > 0) {
    // ranks_per_host consecutive ranks per machine; ranks on one machine talk through its loopback,
    // which carries the rank-to-rank path a ping-pong measured (NIC, switch, NIC).
    const int per_host = m.ranks_per_host();
    const int machines = (slaves + 1 + per_host - 1) / per_host;
    xml << "  <cluster id=\"switch\" prefix=\"node-\" suffix=\"\" radical=\"0-" << (machines - 1) << "\" speed=\""
        << number(ref * m.homogeneous_speed) << "f\"" << core_attribute(m) << " bw=\""
        << number(m.value("nic_bandwidth")) << "Bps\" lat=\"" << number(m.value("nic_latency")) << "s\" bb_bw=\""
        << number(m.value("switch_bandwidth")) << "Bps\" bb_lat=\"" << number(m.value("switch_latency")) << "s\"";
    if (per_host > 1)
      xml << " loopback_bw=\"" << number(m.value("nic_bandwidth")) << "Bps\" loopback_lat=\""
          << number(2 * m.value("nic_latency") + m.value("switch_latency")) << "s\"";
    xml << " sharing_policy=\"SPLITDUPLEX\"/>\n";
    for (int i = 0; i < machines; ++i)
      write_host_lines(hostfile, "node-" + std::to_string(i), std::min(per_host, slaves + 1 - i * per_host));
  } else {
    xml << "  <zone id=\"switch\" routing=\"Cluster\">\n";
    for (int i = 0; i <= slaves; ++i) {
      const auto& h = m.hosts[std::size_t(i)];
      xml << "    <host id=\"" << h.name << "\" speed=\"" << number(ref * h.speed) << "f\"" << core_attribute(m)
          << "/>\n"
          << "    <link id=\"" << h.name << "-nic\" bandwidth=\"" << number(m.value("nic_bandwidth"))
          << "Bps\" latency=\"" << number(m.value("nic_latency")) << "s\" sharing_policy=\"SPLITDUPLEX\"/>\n"
          << "    <host_link id=\"" << h.name << "\" up=\"" << h.name << "-nic_UP\" down=\"" << h.name
          << "-nic_DOWN\"/>\n";
      hostfile << h.name << "\n";
    }
    xml << "    <backbone id=\"switch_fabric\" bandwidth=\"" << number(m.value("switch_bandwidth"))
        << "Bps\" latency=\"" << number(m.value("switch_latency")) << "s\"/>\n"
        << "  </zone>\n";
  }
  xml << "</platform>\n";
  if (!xml || !hostfile) throw InputError(directory + ": cannot write the generated platform");
  // CM02: max-min sharing with the latencies and bandwidths as given. SMPI's default model carries
  // message-size factors fitted on InfiniBand, which describe neither a VM bridge nor Gigabit Ethernet.
  g.smpirun_config = {"network/model:CM02",
                      // TCP acknowledgements: each flow also loads the reverse path with 5% of its rate.
                      "network/crosstraffic:1",
                      // A send up to this size returns at once (eager protocol, kernel socket
                      // buffers); a larger one waits for the matching receive (rendezvous). Either
                      // way the data crosses when the receiver takes it: the receiving rank's CPU
                      // copies it in, so a master receives from its slaves one at a time.
                      "smpi/send-is-detached-thresh:" + number(m.value("eager_threshold"))};
  // A polling rank's MPI_Test must cost only what the model charges, not SMPI's injected sleep.
  if (m.host_costs().poll_slice_s > 0 || m.host_costs().scheduler_tick_s > 0) g.smpirun_config.push_back("smpi/test:0");
  if (!m.size_factors.empty()) {
    // Measured size factors need SMPI's network model (CM02 plus the factors); its factors
    // fitted on InfiniBand are replaced by the platform's own.
    g.smpirun_config[0] = "network/model:SMPI";
    g.smpirun_config.push_back("smpi/lat-factor:" + simgrid_factor_string(m.size_factors.latency));
    g.smpirun_config.push_back("smpi/bw-factor:" + simgrid_factor_string(m.size_factors.bandwidth));
  }
  return g;
}

}  // namespace gisim
