#pragma once
// Platform models: JSON files in platforms/ whose every parameter carries its value, unit and
// origin (paper, calibration, datasheet, assumption). gisim turns one into a SimGrid platform XML
// and an smpirun hostfile for a run of N slaves.
//
// kinds:
//   vm_host          the paper's virtual environment (section 4.1.1): the master and all slave VMs
//                    on one physical host ("Machine Alpha"), talking through a virtual bridge that
//                    is modelled as the host's loopback link.
//   switched_cluster one machine per rank on a switch (the paper's Gigabit Beowulf, section 4.1.2,
//                    Fig. 4), listed host by host (heterogeneous) or as a homogeneous node count
//                    (what-if runs of thousands of nodes).
//   fat_tree_cluster one machine per rank on a non-blocking fat tree of identical switches (an
//                    InfiniBand-class interconnect, SimGrid's FAT_TREE cluster topology), sized by
//                    gisim for the run's node count.
//
// A homogeneous `nodes` block's `count` is the number of SLAVE machines it holds; the master runs
// on one more machine of the same kind (a run of N slaves has N + 1 hosts).
//
// An optional "oversubscription" block models ranks that share cores: cores per host, ranks per
// host (consecutive ranks fill a host, master first) and the time slice in which a rank blocked in
// MPI busy-polls (MPICH does) when its host holds more of the cell's ranks than cores. Without it
// a blocked rank holds no core, SimGrid's default.
#include "common/documented_parameters.hpp"
#include "common/run_plan.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace gisim {

using PlatformParameter = DocumentedParameter;

struct PlatformHost {
  std::string name;
  double speed = 1.0;  // relative to the reference core (compute_charge.hpp)
};

// SMPI's piecewise message-size factors (SimGrid 3.32 `smpi/lat-factor`, `smpi/bw-factor`): a
// message of at least `from_bytes` (and less than the next entry's) has its route latency
// multiplied by the latency factor and its bandwidth by the bandwidth factor; a message smaller
// than the first entry's bound gets factor 1.
struct SizeFactor {
  std::int64_t from_bytes = 0;
  double factor = 1.0;
};

struct MessageSizeFactors {
  std::vector<SizeFactor> latency, bandwidth;  // empty: the CM02 model, one latency and bandwidth at every size
  std::string origin;
  bool empty() const { return latency.empty() && bandwidth.empty(); }
};

// "bound:factor;bound:factor", the form SimGrid's configuration takes.
std::string simgrid_factor_string(const std::vector<SizeFactor>& factors);

struct PlatformModel {
  std::string file;
  std::string kind;  // "vm_host" | "switched_cluster" | "fat_tree_cluster"
  std::string description;
  std::map<std::string, PlatformParameter> parameters;
  std::vector<PlatformHost> hosts;  // switched_cluster: host 0 runs the master
  int homogeneous_slaves = 0;       // `nodes.count`: slave machines, the master's comes on top
  double homogeneous_speed = 1.0;
  std::string nodes_origin;
  MessageSizeFactors size_factors;  // optional "message_size_factors" block
  TrainGaps train_gaps;             // optional "message_trains" block (common/train_gaps.hpp)
  std::string train_gaps_origin;
  TokenBucket token_bucket;  // optional "token_bucket" block (common/token_bucket.hpp)
  std::string token_bucket_origin;
  bool has_oversubscription = false;  // optional "oversubscription" block (its values in `parameters`)

  double value(const std::string& name) const { return parameters.at(name).value; }
  // How many slaves the platform can hold (one rank per machine; VMs on the vm_host).
  int max_slaves() const;
  HostCosts host_costs() const;
  // Cores of each machine (vm_host: physical_cores) and ranks placed on one machine.
  int cores_per_host() const;
  int ranks_per_host() const;
};

// Parameter names each kind requires, with their allowed ranges (documented in platforms/README.md).
const std::vector<ParameterSpec>& parameter_specs(const std::string& kind);
// The parts of parameter_specs: the costs every kind carries, and those of one kind alone.
const std::vector<ParameterSpec>& cost_parameter_specs();
const std::vector<ParameterSpec>& kind_parameter_specs(const std::string& kind);
// The optional "oversubscription" block's parameters for a kind (vm_host: the poll slice only, its
// cores are physical_cores and every rank is on its one host).
const std::vector<ParameterSpec>& oversubscription_parameter_specs(const std::string& kind);
// Those the block may leave out (scheduler_tick), for the kinds that take them.
const std::vector<ParameterSpec>& oversubscription_optional_specs(const std::string& kind);
// The required ones and those optional ones for which `given` says yes.
std::vector<ParameterSpec> oversubscription_specs_of(const std::string& kind,
                                                     const std::function<bool(const char*)>& given);

PlatformModel load_platform_model(const std::string& path);
void save_platform_model(const PlatformModel& model, const std::string& path);

// The fat tree gisim builds for `hosts` machines of a fat_tree_cluster: each switch has `ports`
// ports, half down and half up (full bisection), with as few levels as hold them all. SimGrid's
// FAT_TREE topology needs exactly prod(down) nodes, so `nodes` may exceed `hosts` (idle spares).
struct FatTreeShape {
  int levels = 0;
  std::vector<int> down, up;
  long long nodes = 0;
  std::string topo_parameters() const;  // SimGrid's "levels;down,...;up,...;links,..."
};
FatTreeShape fat_tree_shape(long long hosts, int ports);

// Writes `platform.xml` and `hostfile` for `slaves` slaves into `directory`; returns their paths.
struct GeneratedPlatform {
  std::string xml_path;
  std::string hostfile_path;
  std::vector<std::string> smpirun_config;  // extra --cfg= options the model needs
};
GeneratedPlatform generate_simgrid_platform(const PlatformModel& model, int slaves, const std::string& directory);

}  // namespace gisim
