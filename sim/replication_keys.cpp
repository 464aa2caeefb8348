#include "replication_keys.hpp"

#include <algorithm>
#include <string>

namespace gisim {

ReplicationParameters read_replication_keys(const JsonObjectReader& cycle,
                                            const std::optional<JsonObjectReader>& replication, int frames,
                                            const std::vector<int>& machines) {
  ReplicationParameters r;
  const int fewest = machines.empty() ? 1 : *std::min_element(machines.begin(), machines.end());
  if (replication) {
    const JsonObjectReader& k = *replication;
    r.replicas = int(k.integer_or("replicas", r.replicas, 1, 64));
    r.leaves_per_partition = int(k.integer_or("leaves_per_partition", r.leaves_per_partition, 1, 64));
    r.rebalance_every = int(k.integer_or("rebalance_every", r.rebalance_every, 0, 100000));
    if (const auto slow = k.optional_object("straggler")) {
      r.slow_slave = int(slow->integer("slave", 1, fewest));
      r.slow_from_frame = int(slow->integer_or("from_frame", 0, 0, frames - 1));
      r.slowdown = slow->number("slowdown", 1, 1e6);
      slow->finish();
    }
    if (const auto stop = k.optional_object("stop")) {
      r.stop_slave = int(stop->integer("slave", 1, fewest));
      r.stop_at_frame = int(stop->integer("at_frame", 0, frames - 1));
      stop->finish();
      if (r.replicas < 2)
        k.fail("stop", "needs replicas >= 2: with one replica the stopped slave's partition would be lost");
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
