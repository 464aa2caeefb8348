#pragma once
// The replicated design's scenario keys (cycle.replication, scenarios/README.md), read and checked
// against the sweep: every slave count must be a multiple of the replica count, and a straggler or a
// stopped slave must exist in every cell and, for a stop, leave its partition a live replica.
#include "common/run_plan.hpp"
#include "json_reader.hpp"

#include <optional>
#include <string>
#include <vector>

namespace gisim {

// `replication` is cycle.replication when given; `cycle` names the key when it is not.
ReplicationParameters read_replication_keys(const JsonObjectReader& cycle,
                                            const std::optional<JsonObjectReader>& replication, int frames,
                                            const std::vector<int>& machines, const std::string& scene_file);

}  // namespace gisim
