// image_space: distributed photon mapping without partitioning, the baseline the partitioned
// designs are measured against (the memory-for-traffic trade).
//
// Who sends a photon where: nobody. Slave s emits its own photons, ids [first_s, first_s + n_s) of
// the frame's N (an even split, photons_for_slave), and traces them through the whole scene; a photon
// that leaves the scene's box has escaped. Photons are keyed by their identity (design principle 3),
// so the union of the slaves' maps equals one slave's map hit for hit.
// When a frame ends: when the master has every slave's hits (one report and one hit message per
// slave; the report first, so the master sizes the hit buffer by what was stored).
// What each rank holds: every slave the whole scene, its BVH, its photons and hits; the master the
// merged map. A per-slave memory limit smaller than the scene is refused before anything is sent.
#include "common/design_catalogue.hpp"

namespace {
// Offsets in the design's block of MPI tags (common/design_catalogue.hpp).
enum ImageSpaceTag : int {
  kTagScene,   // master -> slave, once: the scene's size, the scene, the light table
  kTagReport,  // slave -> master: what its photons became
  kTagHits,    // slave -> master: its packed hits
  kImageSpaceTags,
};
}  // namespace

namespace gisim::design_facts {
DesignFacts image_space() {
  DesignFacts f;
  f.design = "image_space";
  f.traffic = {"physical", "sampled"};
  f.distribution = "image_space";
  f.source = "rank/designs/image_space.cpp";
  f.sends = "nowhere: slave s traces its own photons through the whole scene; the maps are merged at the master";
  f.frame_ends = "one report and one hit message per slave";
  f.holds = "the whole scene (refused by `validate` and `run` where `memory_limit_per_rank_MiB` is smaller)";
  f.tags = kImageSpaceTags;
  f.payload_tags = {kTagHits};
  return f;
}
}  // namespace gisim::design_facts

#ifndef GISIM_DESIGN_FACTS_ONLY

#include "rank/design.hpp"

#include "common/partition_message.hpp"
#include "common/slave_memory.hpp"
#include "common/worst_case_traffic.hpp"
#include "rank/leaf_bouncer.hpp"

#include "emission.hpp"
#include "kdtree.hpp"
#include "scene_loader.hpp"
#include "scene_motion.hpp"
#include "wire_format.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace gisim::designs {

namespace {

const TagBlock mpi_tag{design_facts::image_space()};

struct ImageSpaceReport {
  std::uint64_t emitted = 0, escaped = 0, absorbed = 0, cut_at_limit = 0, numerical = 0, hits = 0;
};

class ImageSpace final : public Design {
 public:
  explicit ImageSpace(const DesignContext& cell)
      : plan_(cell.plan),
        channel_(cell.channel),
        machines_(cell.machines),
        photons_(cell.photons),
        rank_(cell.rank),
        format_(cell.format),
        backend_(cell.backend()) {
    if (rank_ == 0) {
      send_scene();
    } else {
      receive_scene();
    }
  }

  void run_frame(int frame, FrameRecord& record) override {
    if (rank_ == 0) {
      master_frame(record);
    } else {
      slave_frame(frame);
    }
  }

  std::size_t memory_bytes() const override {
    std::size_t b = (bouncer_ ? bouncer_->memory_bytes() : 0) + held_bytes(lights_.lights) + held_bytes(lights_.first) +
                    held_bytes(photons_buffer_) + held_bytes(streams_.floats) + held_bytes(batch_.left) +
                    held_bytes(batch_.hits) + held_bytes(out_hits_) + held_bytes(photon_map_);
    for (const auto& v : hit_buffers_) b += held_bytes(v);
    return b;
  }

  std::string conservation_failure(const FrameRecord& record) const override {
    return photon_budget_failure(record.budget);
  }

  const std::vector<Hit>* photon_map() const override { return &photon_map_; }

 private:
  void send_scene() {
    const Scene scene = load_scene(plan_.physical.scene_file);
    // The same single leaf one slave of the master design gets: the whole scene's box.
    PartitionOptions options;
    options.leaf_count = 1;
    options.slave_count = 1;
    const Partition whole = build_partition(scene, options);
    SlavePartition share;
    share.leaf_box = whole.leaves.at(0).box;
    share.triangles = scene.triangles;
    share.spheres = scene.spheres;
    share.materials = flatten_materials(scene.materials);
    const double needed = held_geometry_bytes(share.triangles.size(), share.spheres.size(), share.materials.size());
    if (plan_.physical.memory_limit_bytes > 0 && needed > plan_.physical.memory_limit_bytes)
      throw std::runtime_error(
          plan_.physical.memory_limit_source + ": design image_space gives every slave the whole scene (" +
          std::to_string(share.triangles.size()) + " triangles and " + std::to_string(share.spheres.size()) +
          " spheres with their BVH: " + mib_text(needed) + "), more than the limit of " +
          mib_text(plan_.physical.memory_limit_bytes) + " per rank; use a partitioned design");
    const std::vector<std::uint8_t> message = encode_partition(share);
    lights_ = build_light_table(scene.lights, std::uint32_t(photons_));
    const std::uint64_t sizes[3] = {message.size(), lights_.lights.size(), lights_.first.size()};
    for (int s = 1; s <= machines_; ++s) {
      channel_.send(sizes, sizeof sizes, s, mpi_tag(kTagScene));
      channel_.send(message.data(), message.size(), s, mpi_tag(kTagScene));
      channel_.send(lights_.lights.data(), lights_.lights.size() * sizeof(Light), s, mpi_tag(kTagScene));
      channel_.send(lights_.first.data(), lights_.first.size() * sizeof(std::uint32_t), s, mpi_tag(kTagScene));
    }
    hit_buffers_.resize(std::size_t(machines_) + 1);
  }

  void receive_scene() {
    std::uint64_t sizes[3] = {0, 0, 0};
    channel_.receive(sizes, sizeof sizes, 0, mpi_tag(kTagScene));
    std::vector<std::uint8_t> message(sizes[0]);
    channel_.receive(message.data(), message.size(), 0, mpi_tag(kTagScene));
    bouncer_ = std::make_unique<LeafBouncer>(plan_, decode_partition(message), backend_);
    // Moving spheres: the slave holds the whole scene (spheres in scene order) and moves them
    // itself every frame; nothing is ever reallocated.
    motions_ = load_sphere_motions(plan_.physical.scene_file);
    spheres_at_frame0_ = bouncer_->share().spheres;
    lights_.lights.resize(sizes[1]);
    lights_.first.resize(sizes[2]);
    channel_.receive(lights_.lights.data(), lights_.lights.size() * sizeof(Light), 0, mpi_tag(kTagScene));
    channel_.receive(lights_.first.data(), lights_.first.size() * sizeof(std::uint32_t), 0, mpi_tag(kTagScene));
  }

  void slave_frame(int frame) {
    const auto& dev = plan_.physical.slave_device;
    const std::int64_t n = photons_for_slave(photons_, machines_, rank_);
    std::int64_t first = 0;
    for (int s = 1; s < rank_; ++s) first += photons_for_slave(photons_, machines_, s);
    meter_.start();
    if (!motions_.empty()) {
      std::vector<Sphere> spheres = spheres_at_frame0_;
      for (const SphereMotion& m : motions_)
        spheres[m.sphere] = sphere_at_frame(spheres_at_frame0_[m.sphere], m.velocity, frame);
      bouncer_->set_spheres(std::move(spheres));
    }
    meter_.account(bouncer_->begin_frame(frame, counters_));
    meter_.start();
    kernels::emit_photons(bouncer_->backend(), lights_, plan_.physical.seed, std::uint32_t(frame), std::uint32_t(first),
                          std::uint32_t(n), streams_, counters_);
    photons_buffer_ = streams_.to_photons();
    bouncer_->bounce(photons_buffer_, batch_, counters_);
    ImageSpaceReport report;
    report.emitted = photons_buffer_.size();
    report.escaped = batch_.left.size();  // left the whole scene's box: nothing further along the ray
    report.absorbed = batch_.report.absorbed;
    report.cut_at_limit = batch_.report.cut_at_limit;
    report.numerical = batch_.report.numerical;
    report.hits = batch_.stored;
    out_hits_.clear();
    pack_hits(batch_.hits.data(), batch_.stored, format_, out_hits_, counters_);
    meter_.account(dev.launch(photons_buffer_.size(), dev.emit_photons_per_s) +
                   dev.launch(batch_.bvh_nodes, dev.bounce_bvh_nodes_per_s) + dev.to_host(out_hits_.size()) +
                   plan_.costs.slave_element_s * double(batch_.stored));
    channel_.send(&report, sizeof report, 0, mpi_tag(kTagReport));
    channel_.send(out_hits_.data(), out_hits_.size(), 0, mpi_tag(kTagHits));
  }

  void master_frame(FrameRecord& record) {
    record.budget.emitted = std::uint64_t(photons_);
    record.photons_left_partition.assign(std::size_t(machines_), 0);
    record.rounds = 1;
    std::vector<ImageSpaceReport> reports(std::size_t(machines_) + 1);
    std::vector<MPI_Request> requests;
    for (int s = 1; s <= machines_; ++s)
      requests.push_back(
          channel_.post_receive(&reports[std::size_t(s)], sizeof(ImageSpaceReport), s, mpi_tag(kTagReport)));
    for (std::size_t done = 0; done < std::size_t(machines_); ++done) {
      int index = 0;
      channel_.wait_any_receive(requests, &index);
    }
    // Every slave's hits, sized by what it stored, taken as they arrive and merged in slave order.
    requests.clear();
    std::vector<int> slave_of;
    for (int s = 1; s <= machines_; ++s) {
      const ImageSpaceReport& r = reports[std::size_t(s)];
      record.budget.escaped += r.escaped;
      record.budget.absorbed += r.absorbed;
      record.budget.cut_at_limit += r.cut_at_limit;
      record.budget.numerical += r.numerical;
      auto& buffer = hit_buffers_[std::size_t(s)];
      const std::size_t bytes = std::size_t(r.hits) * hit_bytes(format_);
      if (buffer.size() < bytes) buffer.resize(bytes);
      requests.push_back(channel_.post_receive(buffer.data(), bytes, s, mpi_tag(kTagHits)));
      slave_of.push_back(s);
    }
    std::vector<std::size_t> received(std::size_t(machines_) + 1, 0);
    for (std::size_t done = 0; done < slave_of.size(); ++done) {
      int index = 0;
      const ReceivedMessage m = channel_.wait_any_receive(requests, &index);
      received[std::size_t(slave_of[std::size_t(index)])] = m.bytes;
    }
    meter_.start();
    photon_map_.clear();
    for (int s = 1; s <= machines_; ++s)
      unpack_hits(hit_buffers_[std::size_t(s)].data(), received[std::size_t(s)], format_, photon_map_, counters_);
    record.hits_returned = photon_map_.size();
    record.budget.hits_stored = photon_map_.size();
    meter_.account(plan_.costs.master_element_s * double(photon_map_.size()));
  }

  const RunPlan& plan_;
  Channel& channel_;
  int machines_;
  std::int64_t photons_;
  int rank_ = 0;
  WireFormat format_;
  kernels::Backend backend_;  // this rank's kernels (a slave's bounce)
  WorkCounters counters_;
  LightTable lights_;
  std::unique_ptr<LeafBouncer> bouncer_;
  std::vector<SphereMotion> motions_;      // the scene's moving spheres
  std::vector<Sphere> spheres_at_frame0_;  // the whole scene's spheres as loaded
  kernels::PhotonStreams streams_;
  std::vector<Photon> photons_buffer_;
  BounceBatch batch_;
  std::vector<std::uint8_t> out_hits_;
  std::vector<std::vector<std::uint8_t>> hit_buffers_;
  std::vector<Hit> photon_map_;
};

}  // namespace

std::unique_ptr<Design> image_space(const DesignContext& cell) { return std::make_unique<ImageSpace>(cell); }

}  // namespace gisim::designs

#endif  // GISIM_DESIGN_FACTS_ONLY
