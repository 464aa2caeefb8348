#include "rank/designs/peer_exchange.hpp"

namespace gisim::designs {

double emit_frame(const RunPlan& plan, kernels::Backend backend, const LightTable& lights, int frame,
                  std::int64_t count, kernels::PhotonStreams& streams, std::vector<Photon>& photons,
                  WorkCounters& counters) {
  kernels::emit_photons(backend, lights, plan.physical.seed, std::uint32_t(frame), 0, std::uint32_t(count), streams,
                        counters);
  photons = streams.to_photons();
  const auto& dev = plan.physical.master_device;
  return dev.launch(photons.size(), dev.emit_photons_per_s);
}

void send_tree(Channel& channel, const Partition& tree, int machines, int tag) {
  const std::uint64_t sizes[2] = {tree.nodes.size(), tree.leaves.size()};
  for (int s = 1; s <= machines; ++s) {
    channel.send(sizes, sizeof sizes, s, tag);
    channel.send(tree.nodes.data(), sizes[0] * sizeof(KdNode), s, tag);
    channel.send(tree.leaves.data(), sizes[1] * sizeof(KdLeaf), s, tag);
    channel.send(&tree.bounds, sizeof(AABB), s, tag);
  }
}

void receive_tree(Channel& channel, Partition& tree, int tag) {
  std::uint64_t sizes[2] = {0, 0};
  channel.receive(sizes, sizeof sizes, 0, tag);
  tree.nodes.resize(sizes[0]);
  tree.leaves.resize(sizes[1]);
  channel.receive(tree.nodes.data(), sizes[0] * sizeof(KdNode), 0, tag);
  channel.receive(tree.leaves.data(), sizes[1] * sizeof(KdLeaf), 0, tag);
  channel.receive(&tree.bounds, sizeof(AABB), 0, tag);
}

std::vector<ReceivedPart> exchange_round(RankGroup& group, const std::vector<std::uint8_t>& send,
                                         const std::vector<PeerMessage>& messages, std::vector<std::uint8_t>& receive,
                                         int tag) {
  int ranks = 0;
  MPI_Comm_size(group.comm(), &ranks);
  std::vector<std::uint64_t> send_bytes(std::size_t(ranks), 0), receive_bytes;
  for (const PeerMessage& m : messages) send_bytes[std::size_t(m.peer)] += m.bytes;
  group.all_to_all(send_bytes, receive_bytes);
  std::size_t incoming = 0;
  for (std::uint64_t b : receive_bytes) incoming += std::size_t(b);
  // Grown, never shrunk: growing writes zeros over the new part, and round sizes go up and down.
  if (receive.size() < incoming) receive.resize(incoming);
  std::vector<ReceivedPart> parts;
  std::vector<MPI_Request> receives, sends;
  std::size_t at = 0;
  for (int r = 0; r < ranks; ++r) {
    const std::size_t bytes = std::size_t(receive_bytes[std::size_t(r)]);
    if (bytes == 0) continue;
    receives.push_back(group.post_receive(receive.data() + at, bytes, r, tag));
    parts.push_back(ReceivedPart{r, at, bytes});
    at += bytes;
  }
  for (const PeerMessage& m : messages)
    if (m.bytes > 0) sends.push_back(group.post_send(send.data() + m.offset, m.bytes, m.peer, tag));
  group.wait(receives, sends);
  return parts;
}

void gather_slave_counts(RankGroup& group, int machines, const SlaveCounts& mine, FrameRecord& record) {
  std::vector<SlaveCounts> all;
  group.gather(&mine, sizeof mine, all);
  if (all.empty()) return;  // not the master
  record.photons_left_partition.assign(std::size_t(machines), 0);
  for (std::size_t r = 0; r < all.size(); ++r) {
    const SlaveCounts& c = all[r];
    record.budget.escaped += c.escaped;
    record.budget.absorbed += c.absorbed;
    record.budget.cut_at_limit += c.cut_at_limit;
    record.budget.numerical += c.numerical;
    record.budget.hits_stored += c.hits;
    if (r > 0) record.photons_left_partition[r - 1] = c.left;
    record.photons_handed_between_slaves += c.handed;
  }
}

void gather_hits(RankGroup& group, int machines, const std::vector<Hit>& hits, WireFormat format, double element_s,
                 ComputeMeter& meter, WorkCounters& counters, std::vector<std::uint8_t>& send,
                 std::vector<std::uint8_t>& receive, std::vector<Hit>& map, int tag) {
  int rank = 0;
  MPI_Comm_rank(group.comm(), &rank);
  const std::uint64_t mine = rank == 0 ? 0 : hits.size();
  std::vector<std::uint64_t> counts;
  group.gather(&mine, sizeof mine, counts);
  if (rank != 0) {
    send.clear();
    pack_hits(hits.data(), hits.size(), format, send, counters);
    group.send(send.data(), send.size(), 0, tag);
    return;
  }
  map.clear();
  for (int s = 1; s <= machines; ++s) {
    if (!group.takes_part(s)) continue;
    const std::size_t bytes = std::size_t(counts[std::size_t(s)]) * hit_bytes(format);
    if (receive.size() < bytes) receive.resize(bytes);
    const ReceivedMessage m = group.receive(receive.data(), bytes, s, tag);
    meter.start();
    const std::size_t before = map.size();
    unpack_hits(receive.data(), m.bytes, format, map, counters);
    meter.account(element_s * double(map.size() - before));
  }
}

}  // namespace gisim::designs
