#include "rank/moving_spheres.hpp"

#include "geometry.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace gisim {

namespace {

static_assert(std::is_trivially_copyable<MovingSphere>::value, "shipped as bytes");

template <class T>
void append(std::vector<std::uint8_t>& out, const T& value) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof value);
}

template <class T>
T take(const std::uint8_t* data, std::size_t bytes, std::size_t& at) {
  if (at + sizeof(T) > bytes) throw std::runtime_error("moving spheres: truncated message");
  T value;
  std::memcpy(&value, data + at, sizeof value);
  at += sizeof value;
  return value;
}

bool overlaps(const AABB& a, const AABB& b) {
  return a.lo.x <= b.hi.x && a.hi.x >= b.lo.x && a.lo.y <= b.hi.y && a.hi.y >= b.lo.y && a.lo.z <= b.hi.z &&
         a.hi.z >= b.lo.z;
}

// One setup entry: the sphere's index among the share's spheres, and which moving sphere it is.
struct SetupEntry {
  std::uint32_t local_index;
  std::uint32_t id;
  Vec3 velocity;
};

}  // namespace

SphereReallocation::SphereReallocation(std::vector<SphereMotion> motions, const Scene& scene,
                                       const Partition& partition)
    : partition_(partition), first_sphere_id_(std::uint32_t(scene.triangles.size())) {
  const std::uint32_t first_sphere = first_sphere_id_;
  for (const SphereMotion& m : motions) {
    moving_.push_back(MovingSphere{m.sphere, scene.spheres.at(m.sphere), m.velocity});
    std::vector<std::uint32_t> slaves;
    for (std::uint32_t l = 0; l < partition.leaves.size(); ++l) {
      const auto prims = partition.primitives_of_leaf(l);
      if (std::binary_search(prims.begin(), prims.end(), first_sphere + m.sphere))
        slaves.push_back(partition.leaves[l].slave);
    }
    std::sort(slaves.begin(), slaves.end());
    slaves.erase(std::unique(slaves.begin(), slaves.end()), slaves.end());
    holders_.push_back(slaves);
  }
  placed_ = holders_;
}

std::vector<std::uint8_t> SphereReallocation::setup_message(std::uint32_t slave) const {
  // The share holds the slave's spheres in ascending id (extract_slave_scene), so a moving sphere's
  // local index is how many of the slave's spheres come before it.
  const std::vector<std::uint32_t> prims = partition_.primitives_of_slave(slave);
  const std::uint32_t first_sphere =
      std::uint32_t(std::find_if(prims.begin(), prims.end(), [&](std::uint32_t id) { return id >= first_sphere_id_; }) -
                    prims.begin());
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < moving_.size(); ++i) {
    if (!std::binary_search(placed_[i].begin(), placed_[i].end(), slave)) continue;
    const std::uint32_t global = first_sphere_id_ + moving_[i].id;
    const auto at = std::lower_bound(prims.begin(), prims.end(), global);
    append(out, SetupEntry{std::uint32_t(at - prims.begin()) - first_sphere, moving_[i].id, moving_[i].velocity});
  }
  return out;
}

namespace {

// One reallocation message: the counts, the spheres added, the ids removed (empty: no change).
std::vector<std::uint8_t> encode_reallocation(const std::vector<MovingSphere>& adds,
                                              const std::vector<std::uint32_t>& removes) {
  std::vector<std::uint8_t> out;
  if (adds.empty() && removes.empty()) return out;
  append(out, std::uint32_t(adds.size()));
  append(out, std::uint32_t(removes.size()));
  for (const MovingSphere& m : adds) append(out, m);
  for (std::uint32_t id : removes) append(out, id);
  return out;
}

}  // namespace

std::vector<std::vector<std::uint8_t>> SphereReallocation::advance(int frame, Scene* scene,
                                                                   std::uint64_t& reallocated) {
  const std::size_t slaves = partition_.slave_count;
  std::vector<std::vector<MovingSphere>> adds(slaves);
  std::vector<std::vector<std::uint32_t>> removes(slaves);
  for (std::size_t i = 0; i < moving_.size(); ++i) {
    const MovingSphere& m = moving_[i];
    const Sphere now = sphere_at_frame(m.at_frame0, m.velocity, frame);
    if (scene) scene->spheres[m.id] = now;
    const AABB box = bounds_of(now);
    std::vector<std::uint32_t> holders;
    for (const KdLeaf& leaf : partition_.leaves)
      if (overlaps(box, leaf.box)) holders.push_back(leaf.slave);
    std::sort(holders.begin(), holders.end());
    holders.erase(std::unique(holders.begin(), holders.end()), holders.end());
    for (std::uint32_t s : holders)
      if (!std::binary_search(holders_[i].begin(), holders_[i].end(), s)) adds[s].push_back(m);
    for (std::uint32_t s : holders_[i])
      if (!std::binary_search(holders.begin(), holders.end(), s)) removes[s].push_back(m.id);
    holders_[i] = std::move(holders);
  }
  std::vector<std::vector<std::uint8_t>> messages(slaves);
  for (std::size_t s = 0; s < slaves; ++s) {
    reallocated += adds[s].size() + removes[s].size();
    messages[s] = encode_reallocation(adds[s], removes[s]);
  }
  return messages;
}

std::vector<std::uint8_t> SphereReallocation::catch_up_message(std::uint32_t slave) const {
  std::vector<MovingSphere> adds;
  std::vector<std::uint32_t> removes;
  for (std::size_t i = 0; i < moving_.size(); ++i) {
    const bool placed = std::binary_search(placed_[i].begin(), placed_[i].end(), slave);
    const bool holds = std::binary_search(holders_[i].begin(), holders_[i].end(), slave);
    if (holds && !placed) adds.push_back(moving_[i]);
    if (placed && !holds) removes.push_back(moving_[i].id);
  }
  return encode_reallocation(adds, removes);
}

std::size_t SphereReallocation::memory_bytes() const {
  std::size_t b = moving_.capacity() * sizeof(MovingSphere);
  for (const auto* list : {&holders_, &placed_})
    for (const auto& h : *list) b += h.capacity() * sizeof(std::uint32_t);
  return b;
}

namespace {
enum MovingTag : int {
  kTagMovingSetup = 4,         // master -> slave, before frame 0: which spheres of its share move
  kTagMovingReallocation = 5,  // master -> slave, at a frame's start: spheres added and removed
};
}  // namespace

MovingObjects::MovingObjects(const RunPlan& plan, Channel& channel, Scene* master_scene,
                             const Partition* master_partition, const SlavePartition* slave_share)
    : plan_(plan), channel_(channel), scene_(master_scene) {
  // Every rank reads which spheres move (a small part of the scene file): a slave must know whether
  // to expect its setup message.
  std::vector<SphereMotion> motions = load_sphere_motions(plan.physical.scene_file);
  animated_ = !motions.empty();
  if (!animated_) return;
  if (master_scene) {
    reallocation_ = std::make_unique<SphereReallocation>(std::move(motions), *master_scene, *master_partition);
    for (std::uint32_t s = 0; s < master_partition->slave_count; ++s) {
      const std::vector<std::uint8_t> setup = reallocation_->setup_message(s);
      const std::uint64_t size = setup.size();  // size first, then the entries (no probing)
      channel.send(&size, sizeof size, int(s) + 1, kTagMovingSetup);
      channel.send(setup.data(), setup.size(), int(s) + 1, kTagMovingSetup);
    }
  } else {
    std::uint64_t size = 0;
    channel.receive(&size, sizeof size, 0, kTagMovingSetup);
    std::vector<std::uint8_t> setup(size);
    channel.receive(setup.data(), setup.size(), 0, kTagMovingSetup);
    share_ = std::make_unique<MovingShare>(slave_share->spheres, setup.data(), setup.size());
    buffer_.resize(reallocation_message_capacity(motions.size()));
  }
}

void MovingObjects::begin_frame(int frame, LeafBouncer* bouncer, FrameRecord* record, ComputeMeter& meter) {
  if (!animated_) return;
  if (reallocation_) {
    meter.start();
    std::uint64_t reallocated = 0;
    const auto messages = reallocation_->advance(frame, scene_, reallocated);
    meter.account(plan_.costs.master_element_s * double(reallocated));
    record->spheres_reallocated += reallocated;
    record->reallocation_bytes += deliver_from_master(channel_, &messages, buffer_, kTagMovingReallocation);
    return;
  }
  const std::size_t mine = deliver_from_master(channel_, nullptr, buffer_, kTagMovingReallocation);
  meter.start();
  if (mine > 0) share_->apply(buffer_.data(), mine);
  bouncer->set_spheres(share_->spheres_at(frame));
  meter.account(plan_.costs.slave_element_s * double(mine > 0));
}

std::size_t MovingObjects::memory_bytes() const {
  return (reallocation_ ? reallocation_->memory_bytes() : 0) + (share_ ? share_->memory_bytes() : 0) +
         buffer_.capacity();
}

std::size_t reallocation_message_capacity(std::size_t moving) {
  return 2 * sizeof(std::uint32_t) + moving * (sizeof(MovingSphere) + sizeof(std::uint32_t));
}

std::size_t deliver_from_master(Channel& channel, const std::vector<std::vector<std::uint8_t>>* messages,
                                std::vector<std::uint8_t>& buffer, int tag) {
  int rank = 0, ranks = 0;
  MPI_Comm_rank(channel.comm(), &rank);
  MPI_Comm_size(channel.comm(), &ranks);
  std::vector<std::uint64_t> sizes(std::size_t(ranks), 0);
  if (messages)
    for (std::size_t s = 0; s < messages->size(); ++s) sizes[s + 1] = (*messages)[s].size();
  channel.all_reduce_sum(sizes);  // who gets a message, and how large
  if (messages) {
    std::size_t sent = 0;
    for (std::size_t s = 0; s < messages->size(); ++s) {
      if ((*messages)[s].empty()) continue;
      channel.send((*messages)[s].data(), (*messages)[s].size(), int(s) + 1, tag);
      sent += (*messages)[s].size();
    }
    return sent;
  }
  const std::size_t mine = std::size_t(sizes[std::size_t(rank)]);
  if (mine == 0) return 0;
  if (buffer.size() < mine) buffer.resize(mine);
  return channel.receive(buffer.data(), mine, 0, tag).bytes;
}

MovingShare::MovingShare(std::vector<Sphere> share_spheres, const std::uint8_t* setup, std::size_t bytes) {
  std::vector<bool> moves(share_spheres.size(), false);
  for (std::size_t at = 0; at < bytes;) {
    const auto e = take<SetupEntry>(setup, bytes, at);
    if (e.local_index >= share_spheres.size())
      throw std::runtime_error("moving spheres: setup names a sphere the share lacks");
    moves[e.local_index] = true;
    moving_.push_back(MovingSphere{e.id, share_spheres[e.local_index], e.velocity});
  }
  for (std::size_t i = 0; i < share_spheres.size(); ++i)
    if (!moves[i]) static_.push_back(share_spheres[i]);
  std::sort(moving_.begin(), moving_.end(), [](const MovingSphere& a, const MovingSphere& b) { return a.id < b.id; });
}

void MovingShare::apply(const std::uint8_t* message, std::size_t bytes) {
  std::size_t at = 0;
  const auto adds = take<std::uint32_t>(message, bytes, at);
  const auto removes = take<std::uint32_t>(message, bytes, at);
  for (std::uint32_t k = 0; k < adds; ++k) moving_.push_back(take<MovingSphere>(message, bytes, at));
  for (std::uint32_t k = 0; k < removes; ++k) {
    const auto id = take<std::uint32_t>(message, bytes, at);
    moving_.erase(std::remove_if(moving_.begin(), moving_.end(), [&](const MovingSphere& m) { return m.id == id; }),
                  moving_.end());
  }
  std::sort(moving_.begin(), moving_.end(), [](const MovingSphere& a, const MovingSphere& b) { return a.id < b.id; });
}

std::vector<Sphere> MovingShare::spheres_at(int frame) const {
  std::vector<Sphere> out = static_;
  for (const MovingSphere& m : moving_) out.push_back(sphere_at_frame(m.at_frame0, m.velocity, frame));
  return out;
}

std::size_t MovingShare::memory_bytes() const {
  return static_.capacity() * sizeof(Sphere) + moving_.capacity() * sizeof(MovingSphere);
}

}  // namespace gisim
