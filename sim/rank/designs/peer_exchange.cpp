#include "rank/designs/peer_exchange.hpp"

#include <algorithm>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>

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

namespace {

// The trees kept for the process: few at a time (one per cell being run), so a list searched in full.
struct SharedTrees {
  std::mutex lock;
  std::vector<std::weak_ptr<const Partition>> kept;
};

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_tree(const Partition& a, const Partition& b) {
  return same_bytes(a.nodes, b.nodes) && same_bytes(a.leaves, b.leaves) &&
         std::memcmp(&a.bounds, &b.bounds, sizeof(AABB)) == 0;
}

// The first message of a routing step: whether any rank heard of is sending, how many counts it
// hands on, and the first few of them (a second message carries the rest).
constexpr std::size_t kCountsInline = 14;
struct CountsHeader {
  std::uint64_t in_flight = 0;
  std::uint64_t count = 0;
  RoutedCount first[kCountsInline];
};

std::size_t header_bytes(std::size_t count) {
  return 2 * sizeof(std::uint64_t) + std::min(count, kCountsInline) * sizeof(RoutedCount);
}

int rank_in(const RankGroup& group) {
  int rank = 0;
  MPI_Comm_rank(group.comm(), &rank);
  return rank;
}

int ranks_in(const RankGroup& group) {
  int ranks = 0;
  MPI_Comm_size(group.comm(), &ranks);
  return ranks;
}

}  // namespace

std::shared_ptr<const Partition> receive_shared_tree(Channel& channel, int tag) {
  static SharedTrees trees;
  auto received = std::make_shared<Partition>();
  receive_tree(channel, *received, tag);
  const std::lock_guard<std::mutex> hold(trees.lock);
  trees.kept.erase(std::remove_if(trees.kept.begin(), trees.kept.end(),
                                  [](const std::weak_ptr<const Partition>& t) { return t.expired(); }),
                   trees.kept.end());
  for (const auto& weak : trees.kept)
    if (auto kept = weak.lock(); kept && same_tree(*kept, *received)) return kept;
  trees.kept.push_back(received);
  return received;
}

std::vector<RoutedCount> counts_by_alltoall(RankGroup& group, const std::vector<PeerMessage>& messages) {
  const int rank = rank_in(group), ranks = ranks_in(group);
  std::vector<std::uint64_t> send_bytes(std::size_t(ranks), 0), receive_bytes;
  for (const PeerMessage& m : messages) send_bytes[std::size_t(m.peer)] += m.bytes;
  group.all_to_all(send_bytes, receive_bytes);
  std::vector<RoutedCount> incoming;
  for (int r = 0; r < ranks; ++r)
    if (receive_bytes[std::size_t(r)] > 0)
      incoming.push_back(RoutedCount{std::uint32_t(r), std::uint32_t(rank), receive_bytes[std::size_t(r)]});
  return incoming;
}

RoutedRound route_counts(RankGroup& group, const std::vector<PeerMessage>& messages, bool sending, int tag) {
  const int rank = rank_in(group), ranks = ranks_in(group);
  std::map<int, std::uint64_t> to_peer;
  for (const PeerMessage& m : messages)
    if (m.bytes > 0) to_peer[m.peer] += m.bytes;
  std::vector<RoutedCount> held, keep, pass, overflow;
  for (const auto& [peer, bytes] : to_peer)
    held.push_back(RoutedCount{std::uint32_t(rank), std::uint32_t(peer), bytes});
  bool in_flight = sending;
  for (int step = 1; step < ranks; step <<= 1) {
    const int to = (rank + step) % ranks, from = (rank - step + ranks) % ranks;
    keep.clear();
    pass.clear();
    for (const RoutedCount& c : held) {
      const int distance = (int(c.destination) - rank + ranks) % ranks;
      ((distance & step) != 0 ? pass : keep).push_back(c);
    }
    CountsHeader out, in;
    out.in_flight = in_flight ? 1 : 0;
    out.count = pass.size();
    std::copy_n(pass.begin(), std::min(pass.size(), kCountsInline), out.first);
    std::vector<MPI_Request> receives{group.post_receive(&in, sizeof in, from, tag)};
    std::vector<MPI_Request> sends{group.post_send(&out, header_bytes(pass.size()), to, tag)};
    group.wait(receives, sends);
    in_flight = in_flight || in.in_flight != 0;
    const std::size_t arriving = std::size_t(in.count);
    keep.insert(keep.end(), in.first, in.first + std::min(arriving, kCountsInline));
    overflow.assign(arriving > kCountsInline ? arriving - kCountsInline : 0, RoutedCount{});
    if (!overflow.empty())
      receives.push_back(group.post_receive(overflow.data(), overflow.size() * sizeof(RoutedCount), from, tag));
    if (pass.size() > kCountsInline)
      sends.push_back(
          group.post_send(pass.data() + kCountsInline, (pass.size() - kCountsInline) * sizeof(RoutedCount), to, tag));
    if (!receives.empty() || !sends.empty()) group.wait(receives, sends);
    keep.insert(keep.end(), overflow.begin(), overflow.end());
    held.swap(keep);
  }
  for (const RoutedCount& c : held)
    if (int(c.destination) != rank) throw std::logic_error("route_counts: a count ended at the wrong rank");
  std::sort(held.begin(), held.end(), [](const RoutedCount& a, const RoutedCount& b) { return a.source < b.source; });
  return RoutedRound{std::move(held), in_flight};
}

std::vector<ReceivedPart> exchange_round(RankGroup& group, const std::vector<std::uint8_t>& send,
                                         const std::vector<PeerMessage>& messages,
                                         const std::vector<RoutedCount>& incoming, std::vector<std::uint8_t>& receive,
                                         int tag) {
  std::size_t total = 0;
  for (const RoutedCount& c : incoming) total += std::size_t(c.bytes);
  // Grown, never shrunk: growing writes zeros over the new part, and round sizes go up and down.
  if (receive.size() < total) receive.resize(total);
  std::vector<ReceivedPart> parts;
  std::vector<MPI_Request> receives, sends;
  std::size_t at = 0;
  for (const RoutedCount& c : incoming) {
    const std::size_t bytes = std::size_t(c.bytes);
    receives.push_back(group.post_receive(receive.data() + at, bytes, int(c.source), tag));
    parts.push_back(ReceivedPart{int(c.source), at, bytes});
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
