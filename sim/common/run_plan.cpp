#include "common/run_plan.hpp"

#include "common/design_catalogue.hpp"

#include "json_reader.hpp"

#include <algorithm>
#include <fstream>

namespace gisim {

int RunPlan::max_machines() const {
  int m = 0;
  for (const auto& c : cells) m = std::max(m, c.machines);
  return m;
}

void write_run_plan(const RunPlan& plan, const std::string& path) {
  nlohmann::json j;
  j["cycle"] = {{"traffic", plan.cycle.traffic},
                {"variant", plan.cycle.variant},
                {"distribution", plan.cycle.distribution},
                {"bounce_limit", plan.cycle.bounce_limit},
                {"frames", plan.cycle.frames},
                {"photon_bytes", plan.cycle.photon_bytes},
                {"hit_bytes", plan.cycle.hit_bytes},
                {"sample_fraction", plan.cycle.sample_fraction}};
  j["costs"] = {{"master_message_s", plan.costs.master_message_s}, {"slave_message_s", plan.costs.slave_message_s},
                {"master_element_s", plan.costs.master_element_s}, {"slave_element_s", plan.costs.slave_element_s},
                {"poll_slice_s", plan.costs.poll_slice_s},         {"scheduler_tick_s", plan.costs.scheduler_tick_s}};
  if (!plan.costs.train_gaps.empty()) j["costs"]["train_gaps"] = train_gaps_json(plan.costs.train_gaps);
  if (!plan.costs.token_bucket.empty()) j["costs"]["token_bucket"] = token_bucket_json(plan.costs.token_bucket);
  if (traffic_uses_scene(plan.cycle.traffic)) {
    const auto& p = plan.physical;
    j["physical"] = {{"scene_file", p.scene_file},
                     {"wire_format", p.wire_format},
                     {"seed", p.seed},
                     {"master_device", kernels::device_model_json(p.master_device)},
                     {"slave_device", kernels::device_model_json(p.slave_device)},
                     {"master_kernels", p.master_kernels},
                     {"slave_kernels", p.slave_kernels},
                     {"memory_limit_bytes", p.memory_limit_bytes},
                     {"memory_limit_source", p.memory_limit_source},
                     {"photon_map_directory", p.photon_map_directory},
                     {"gather_map", p.gather_map},
                     {"peer_counts", p.peer_counts},
                     {"hierarchy_groups", p.hierarchy_groups},
                     {"test_drop_every", p.test_drop_every}};
    const auto& r = p.replication;
    j["physical"]["replication"] = {{"replicas", r.replicas},
                                    {"leaves_per_partition", r.leaves_per_partition},
                                    {"rebalance_every", r.rebalance_every},
                                    {"slow_slave", r.slow_slave},
                                    {"slow_from_frame", r.slow_from_frame},
                                    {"slowdown", r.slowdown},
                                    {"stop_slave", r.stop_slave},
                                    {"stop_at_frame", r.stop_at_frame},
                                    {"reply_deadline_s", r.reply_deadline_s}};
  }
  j["cells"] = nlohmann::json::array();
  for (const auto& c : plan.cells) j["cells"].push_back({{"machines", c.machines}, {"photons", c.photons}});
  if (plan.trace.cell >= 0)
    j["trace"] = {{"cell", plan.trace.cell}, {"frames", plan.trace.frames}, {"directory", plan.trace.directory}};
  std::ofstream out(path);
  out << j.dump(1) << "\n";
  if (!out) throw InputError(path + ": cannot write run plan");
}

RunPlan read_run_plan(const std::string& path) {
  const nlohmann::json j = load_json_file(path);
  JsonObjectReader root(j, path, "");
  RunPlan plan;
  const auto cycle = root.object("cycle");
  plan.cycle.traffic = cycle.choice("traffic", {"worst_case", "physical", "sampled"});
  plan.cycle.variant = cycle.choice("variant", variant_choices());
  plan.cycle.distribution = cycle.choice("distribution", distribution_choices());
  plan.cycle.bounce_limit = int(cycle.integer("bounce_limit", 1, 64));
  plan.cycle.frames = int(cycle.integer("frames", 1, 1000000));
  plan.cycle.photon_bytes = int(cycle.integer("photon_bytes", 1, 4096));
  plan.cycle.hit_bytes = int(cycle.integer("hit_bytes", 1, 4096));
  plan.cycle.sample_fraction = cycle.number("sample_fraction", kMinSampleFraction, 1);
  cycle.finish();
  const auto costs = root.object("costs");
  plan.costs.master_message_s = costs.number("master_message_s", 0, 1);
  plan.costs.slave_message_s = costs.number("slave_message_s", 0, 1);
  plan.costs.master_element_s = costs.number("master_element_s", 0, 1);
  plan.costs.slave_element_s = costs.number("slave_element_s", 0, 1);
  plan.costs.poll_slice_s = costs.number_or("poll_slice_s", 0.0, 0, 0.1);
  plan.costs.scheduler_tick_s = costs.number_or("scheduler_tick_s", 0.0, 0, 0.1);
  if (const auto gaps = costs.optional_object("train_gaps")) {
    plan.costs.train_gaps = read_train_gaps(*gaps);
    gaps->finish();
  }
  if (const auto bucket = costs.optional_object("token_bucket")) {
    plan.costs.token_bucket = read_token_bucket(*bucket);
    bucket->finish();
  }
  costs.finish();
  if (traffic_uses_scene(plan.cycle.traffic)) {
    const auto p = root.object("physical");
    plan.physical.scene_file = p.string("scene_file");
    plan.physical.wire_format = p.choice("wire_format", {"float", "compact"});
    plan.physical.seed = std::uint32_t(p.integer("seed", 0, 0xffffffffLL));
    plan.physical.master_device = kernels::device_model_from_json(p.object("master_device"));
    plan.physical.slave_device = kernels::device_model_from_json(p.object("slave_device"));
    plan.physical.master_kernels = p.choice("master_kernels", {"cpu", "cuda", "auto"});
    plan.physical.slave_kernels = p.choice("slave_kernels", {"cpu", "cuda", "auto"});
    plan.physical.memory_limit_bytes = p.number("memory_limit_bytes", 0, 1e18);
    plan.physical.memory_limit_source = p.string("memory_limit_source");
    plan.physical.photon_map_directory = p.string("photon_map_directory");
    plan.physical.gather_map = p.boolean_or("gather_map", false);
    plan.physical.peer_counts = p.choice_or("peer_counts", "alltoall", {"alltoall", "routed"});
    plan.physical.hierarchy_groups = int(p.integer_or("hierarchy_groups", 0, 0, 1 << 20));
    plan.physical.test_drop_every = int(p.integer("test_drop_every", 0, 1 << 30));
    const auto r = p.object("replication");
    auto& rep = plan.physical.replication;
    rep.replicas = int(r.integer("replicas", 1, 1 << 20));
    rep.leaves_per_partition = int(r.integer("leaves_per_partition", 1, 1 << 10));
    rep.rebalance_every = int(r.integer("rebalance_every", 0, 1 << 20));
    rep.slow_slave = int(r.integer("slow_slave", 0, 1 << 20));
    rep.slow_from_frame = int(r.integer("slow_from_frame", 0, 1 << 20));
    rep.slowdown = r.number("slowdown", 1, 1e6);
    rep.stop_slave = int(r.integer("stop_slave", 0, 1 << 20));
    rep.stop_at_frame = int(r.integer("stop_at_frame", 0, 1 << 20));
    rep.reply_deadline_s = r.number("reply_deadline_s", 0, 86400);
    r.finish();
    p.finish();
  }
  for (const auto& c : root.object_list("cells")) {
    Cell cell;
    cell.machines = int(c.integer("machines", 1, 1 << 20));
    cell.photons = c.integer("photons", 1, std::int64_t(1) << 40);
    c.finish();
    plan.cells.push_back(cell);
  }
  if (const auto t = root.optional_object("trace")) {
    plan.trace.cell = int(t->integer("cell", 0, std::int64_t(plan.cells.size()) - 1));
    plan.trace.frames = int(t->integer("frames", 1, plan.cycle.frames));
    plan.trace.directory = t->string("directory");
    t->finish();
  }
  root.finish();
  return plan;
}

}  // namespace gisim
