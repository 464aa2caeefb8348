#include "rank/designs/leaf_motion.hpp"

#include "scene_motion.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace gisim::designs {

namespace {

enum LeafMotionTag : int {
  kTagLeafMotion = 2,     // master -> slave, after a leaf's share: its motion state
  kTagReallocations = 3,  // master -> slave, at a frame's start: the changes of its leaves
};

// What precedes each leaf's reallocation message in a frame's message to a slave.
struct LeafChange {
  std::uint32_t leaf;
  std::uint32_t bytes;
};

}  // namespace

LeafMotion::LeafMotion(const RunPlan& plan, const Scene* master_scene, const Partition& tree) : plan_(plan) {
  // Every rank reads which spheres move (a small part of the scene file): a slave must know whether
  // motion states follow its shares.
  std::vector<SphereMotion> motions = load_sphere_motions(plan.physical.scene_file);
  animated_ = !motions.empty();
  if (animated_ && master_scene)
    reallocation_ = std::make_unique<SphereReallocation>(std::move(motions), *master_scene, tree);
}

std::size_t LeafMotion::send_leaf(Channel& channel, std::uint32_t leaf, int rank) const {
  if (!animated_) return 0;
  const std::vector<std::uint8_t> setup = reallocation_->setup_message(leaf);
  const std::vector<std::uint8_t> catch_up = reallocation_->catch_up_message(leaf);
  const std::uint64_t sizes[2] = {setup.size(), catch_up.size()};
  channel.send(sizes, sizeof sizes, rank, kTagLeafMotion);
  for (const auto* part : {&setup, &catch_up})
    if (!part->empty()) channel.send(part->data(), part->size(), rank, kTagLeafMotion);
  return sizeof sizes + setup.size() + catch_up.size();
}

void LeafMotion::receive_leaf(Channel& channel, std::uint32_t leaf, const std::vector<Sphere>& share_spheres) {
  if (!animated_) return;
  std::uint64_t sizes[2] = {0, 0};
  channel.receive(sizes, sizeof sizes, 0, kTagLeafMotion);
  std::vector<std::uint8_t> setup(sizes[0]), catch_up(sizes[1]);
  if (!setup.empty()) channel.receive(setup.data(), setup.size(), 0, kTagLeafMotion);
  if (!catch_up.empty()) channel.receive(catch_up.data(), catch_up.size(), 0, kTagLeafMotion);
  shares_.erase(leaf);
  MovingShare& share = shares_.emplace(leaf, MovingShare(share_spheres, setup.data(), setup.size())).first->second;
  if (!catch_up.empty()) share.apply(catch_up.data(), catch_up.size());
}

void LeafMotion::begin_frame(Channel& channel, int frame, const std::function<bool(int)>& receives,
                             const std::function<bool(int, std::uint32_t)>& holds, FrameRecord& record,
                             ComputeMeter& meter) {
  if (!animated_) return;
  if (reallocation_) {
    meter.start();
    std::uint64_t reallocated = 0;
    const std::vector<std::vector<std::uint8_t>> per_leaf = reallocation_->advance(frame, nullptr, reallocated);
    int ranks = 0;
    MPI_Comm_size(channel.comm(), &ranks);
    std::vector<std::vector<std::uint8_t>> messages(std::size_t(ranks - 1));
    std::size_t bundled = 0;
    for (int rank = 1; rank < ranks; ++rank) {
      if (!receives(rank)) continue;
      std::vector<std::uint8_t>& out = messages[std::size_t(rank - 1)];
      for (std::uint32_t leaf = 0; leaf < per_leaf.size(); ++leaf) {
        if (per_leaf[leaf].empty() || !holds(rank, leaf)) continue;
        const LeafChange change{leaf, std::uint32_t(per_leaf[leaf].size())};
        const auto* p = reinterpret_cast<const std::uint8_t*>(&change);
        out.insert(out.end(), p, p + sizeof change);
        out.insert(out.end(), per_leaf[leaf].begin(), per_leaf[leaf].end());
        ++bundled;
      }
    }
    meter.account(plan_.costs.master_element_s * double(reallocated + bundled));
    record.spheres_reallocated += reallocated;
    record.reallocation_bytes += deliver_from_master(channel, &messages, buffer_, kTagReallocations);
    return;
  }
  const std::size_t mine = deliver_from_master(channel, nullptr, buffer_, kTagReallocations);
  meter.start();
  std::size_t applied = 0;
  for (std::size_t at = 0; at < mine; ++applied) {
    LeafChange change{};
    if (at + sizeof change > mine) throw std::runtime_error("replicated: truncated reallocation message");
    std::memcpy(&change, buffer_.data() + at, sizeof change);
    at += sizeof change;
    const auto share = shares_.find(change.leaf);
    if (share == shares_.end() || at + change.bytes > mine)
      throw std::runtime_error("replicated: a reallocation for leaf " + std::to_string(change.leaf) +
                               " this slave does not hold, or truncated");
    share->second.apply(buffer_.data() + at, change.bytes);
    at += change.bytes;
  }
  meter.account(plan_.costs.slave_element_s * double(applied));
}

std::size_t LeafMotion::memory_bytes() const {
  std::size_t b = (reallocation_ ? reallocation_->memory_bytes() : 0) + buffer_.capacity();
  for (const auto& [leaf, share] : shares_) b += share.memory_bytes();
  return b;
}

}  // namespace gisim::designs
