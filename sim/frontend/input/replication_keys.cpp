#include "frontend/input/replication_keys.hpp"

#include "frontend/input/scenario_keys.hpp"

#include "scene_motion.hpp"

#include <algorithm>
#include <string>

namespace gisim {

ReplicationParameters read_replication_keys(const JsonObjectReader& cycle,
                                            const std::optional<JsonObjectReader>& replication, int frames,
                                            const std::vector<int>& machines, const std::string& scene_file) {
  ReplicationParameters r;
  const int fewest = machines.empty() ? 1 : *std::min_element(machines.begin(), machines.end());
  if (replication) {
    const JsonObjectReader& k = *replication;
    r.replicas = int(read_integer_key(k, "cycle.replication.replicas"));
    r.leaves_per_partition = int(read_integer_key(k, "cycle.replication.leaves_per_partition"));
    r.rebalance_every = int(read_integer_key(k, "cycle.replication.rebalance_every"));
    // The table's ranges, then the sweep's: a slave that every cell has, a frame every cell runs.
    auto within = [&](const JsonObjectReader& o, const char* key, std::int64_t value, std::int64_t hi,
                      const char* what) {
      if (value > hi)
        o.fail(key,
               std::to_string(value) + " is out of range; allowed: at most " + std::to_string(hi) + " (" + what + ")");
      return int(value);
    };
    if (const auto slow = k.optional_object("straggler")) {
      r.slow_slave = within(*slow, "slave", read_integer_key(*slow, "cycle.replication.straggler.slave"), fewest,
                            "the fewest slaves in sweep.machines");
      r.slow_from_frame = within(*slow, "from_frame", read_integer_key(*slow, "cycle.replication.straggler.from_frame"),
                                 frames - 1, "cycle.frames - 1");
      r.slowdown = read_number_key(*slow, "cycle.replication.straggler.slowdown");
      slow->finish();
    }
    if (const auto stop = k.optional_object("stop")) {
      r.stop_slave = within(*stop, "slave", read_integer_key(*stop, "cycle.replication.stop.slave"), fewest,
                            "the fewest slaves in sweep.machines");
      r.stop_at_frame = within(*stop, "at_frame", read_integer_key(*stop, "cycle.replication.stop.at_frame"),
                               frames - 1, "cycle.frames - 1");
      stop->finish();
      if (r.replicas < 2)
        k.fail("stop", "needs replicas >= 2: with one replica the stopped slave's partition would be lost");
    }
    if (k.has("reply_deadline_s")) {
      r.reply_deadline_s = read_number_key(k, "cycle.replication.reply_deadline_s");
      if (r.replicas < 2)
        k.fail("reply_deadline_s", "needs replicas >= 2: with one replica a dropped slave's partition would be lost");
      if (!load_sphere_motions(scene_file).empty())
        k.fail("reply_deadline_s", "not with a scene whose spheres move (" + scene_file +
                                       "): their states go by collectives a stopped slave would hold up");
    }
    k.finish();
  }
  for (int m : machines)
    if (m % r.replicas != 0 || m < r.replicas) {
      const std::string message = "is " + std::to_string(r.replicas) + ", but the sweep has " + std::to_string(m) +
                                  " slaves; allowed: a divisor of every slave count in sweep.machines";
      if (replication) replication->fail("replicas", message);
      cycle.fail("replication", "replicas (default " + std::to_string(r.replicas) + ") " + message);
    }
  return r;
}

}  // namespace gisim
