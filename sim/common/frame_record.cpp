#include "common/frame_record.hpp"

namespace gisim {

std::string photon_budget_failure(const PhotonBudget& b) {
  if (b.terminated() == b.emitted) return "";
  return "lost photons: emitted " + std::to_string(b.emitted) + " but escaped " + std::to_string(b.escaped) +
         " + absorbed " + std::to_string(b.absorbed) + " + cut at the bounce limit " + std::to_string(b.cut_at_limit) +
         " + numerical " + std::to_string(b.numerical) + " = " + std::to_string(b.terminated());
}

nlohmann::json to_json(const FrameRecord& r, bool with_wall) {
  nlohmann::json j = {{"cell", r.cell},
                      {"frame", r.frame},
                      {"machines", r.machines},
                      {"photons", r.photons},
                      {"clock", r.clock},
                      {"frame_s", r.frame_s},
                      {"wall_s", r.wall_s},
                      {"rounds", r.rounds},
                      {"master_messages_sent", r.master_messages_sent},
                      {"master_messages_received", r.master_messages_received},
                      {"master_bytes_sent", r.master_bytes_sent},
                      {"master_bytes_received", r.master_bytes_received},
                      {"photons_sent", r.photons_sent},
                      {"photons_returned", r.photons_returned},
                      {"hits_returned", r.hits_returned}};
  if (!with_wall) j.erase("wall_s");
  if (r.budget.emitted > 0) {
    const auto& b = r.budget;
    j["budget"] = {{"emitted", b.emitted},           {"escaped", b.escaped},     {"absorbed", b.absorbed},
                   {"cut_at_limit", b.cut_at_limit}, {"numerical", b.numerical}, {"hits_stored", b.hits_stored}};
    j["photons_left_partition"] = r.photons_left_partition;
    j["photons_handed_between_slaves"] = r.photons_handed_between_slaves;
    // Only designs that move partitions or survive a stop have these (older records lack them).
    if (r.partition_bytes_moved > 0) j["partition_bytes_moved"] = r.partition_bytes_moved;
    if (r.photons_resent > 0) j["photons_resent"] = r.photons_resent;
    if (r.attempts_abandoned > 0) j["attempts_abandoned"] = r.attempts_abandoned;
    if (r.slaves_dropped > 0) j["slaves_dropped"] = r.slaves_dropped;
    if (r.sampled_photons > 0) j["sampled_photons"] = r.sampled_photons;  // traffic "sampled" only
    // Only animated scenes whose spheres cross a leaf boundary have these.
    if (r.spheres_reallocated > 0) j["spheres_reallocated"] = r.spheres_reallocated;
    if (r.reallocation_bytes > 0) j["reallocation_bytes"] = r.reallocation_bytes;
    j["link_bytes"] = r.link_bytes;
    j["rank_memory_bytes"] = r.rank_memory_bytes;
    j["rank_bytes_sent"] = r.rank_bytes_sent;
    nlohmann::json times = nlohmann::json::array();
    for (const auto& t : r.rank_times)
      times.push_back(
          {{"compute_s", t.compute_s}, {"send_s", t.send_s}, {"receive_s", t.receive_s}, {"idle_s", t.idle_s}});
    j["rank_times"] = times;
  }
  return j;
}

FrameRecord frame_record_from_json(const nlohmann::json& j) {
  FrameRecord r;
  r.cell = j.at("cell");
  r.frame = j.at("frame");
  r.machines = j.at("machines");
  r.photons = j.at("photons");
  r.clock = j.at("clock");
  r.frame_s = j.at("frame_s");
  r.wall_s = j.value("wall_s", 0.0);
  r.rounds = j.at("rounds");
  r.master_messages_sent = j.at("master_messages_sent");
  r.master_messages_received = j.at("master_messages_received");
  r.master_bytes_sent = j.at("master_bytes_sent");
  r.master_bytes_received = j.at("master_bytes_received");
  r.photons_sent = j.at("photons_sent");
  r.photons_returned = j.at("photons_returned");
  r.hits_returned = j.at("hits_returned");
  if (j.contains("budget")) {
    const auto& b = j.at("budget");
    r.budget.emitted = b.at("emitted");
    r.budget.escaped = b.at("escaped");
    r.budget.absorbed = b.at("absorbed");
    r.budget.cut_at_limit = b.at("cut_at_limit");
    r.budget.numerical = b.at("numerical");
    r.budget.hits_stored = b.at("hits_stored");
    r.photons_left_partition = j.at("photons_left_partition").get<std::vector<std::uint64_t>>();
    r.photons_handed_between_slaves = j.value("photons_handed_between_slaves", std::uint64_t(0));
    r.partition_bytes_moved = j.value("partition_bytes_moved", std::uint64_t(0));
    r.photons_resent = j.value("photons_resent", std::uint64_t(0));
    r.attempts_abandoned = j.value("attempts_abandoned", std::uint64_t(0));
    r.slaves_dropped = j.value("slaves_dropped", std::uint64_t(0));
    r.sampled_photons = j.value("sampled_photons", std::uint64_t(0));
    r.spheres_reallocated = j.value("spheres_reallocated", std::uint64_t(0));
    r.reallocation_bytes = j.value("reallocation_bytes", std::uint64_t(0));
    r.link_bytes = j.at("link_bytes").get<std::vector<std::uint64_t>>();
    r.rank_memory_bytes = j.at("rank_memory_bytes").get<std::vector<std::uint64_t>>();
    if (j.contains("rank_bytes_sent")) r.rank_bytes_sent = j.at("rank_bytes_sent").get<std::vector<std::uint64_t>>();
    for (const auto& t : j.at("rank_times"))
      r.rank_times.push_back(RankTime{t.at("compute_s"), t.at("send_s"), t.at("receive_s"), t.at("idle_s")});
  }
  return r;
}

}  // namespace gisim
