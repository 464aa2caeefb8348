#include "rank/traffic/sampled_traffic.hpp"

#include "rank/design.hpp"

#include "emission.hpp"
#include "kd_walk.hpp"
#include "photon.hpp"
#include "wire_format.hpp"

#include <algorithm>
#include <cmath>

namespace gisim {

namespace {

// Sample i of n out of a frame of N photons: its photon id and how many of the frame it stands for.
struct SampleWeights {
  std::uint64_t n, total;
  std::uint32_t id(std::uint64_t i) const { return std::uint32_t(i * total / n); }
  std::uint64_t weight(std::uint64_t i) const { return (i + 1) * total / n - i * total / n; }
  // The sample whose id is `id` (ids are distinct since total >= n).
  std::uint64_t weight_of_id(std::uint32_t id) const { return weight((std::uint64_t(id) * n + total - 1) / total); }
};

// Photons as the receiving rank sees them: packed and unpacked in the plan's wire format (the compact
// format is lossy, and the physical cycle bounces and bins what arrives).
void through_wire(std::vector<Photon>& photons, WireFormat format, std::vector<std::uint8_t>& wire, WorkCounters& c) {
  wire.clear();
  pack_photons(photons.data(), photons.size(), format, wire, c);
  photons.clear();
  unpack_photons(wire.data(), wire.size(), format, photons, c);
}

}  // namespace

std::uint64_t sampled_photon_count(std::int64_t photons, double fraction) {
  const double n = std::round(double(photons) * fraction);
  return std::uint64_t(std::clamp(n, 1.0, double(photons)));
}

SampledTrafficModel::SampledTrafficModel(const RunPlan& plan, PartitionedScene whole, std::size_t slaves,
                                         std::int64_t photons)
    : plan_(plan),
      whole_(std::move(whole)),
      photons_(photons),
      sample_(sampled_photon_count(photons, plan.cycle.sample_fraction)) {
  const auto materials = flatten_materials(whole_.scene.materials);
  const kernels::Backend backend = role_backend(plan.physical.slave_kernels);
  for (std::uint32_t s = 0; s < slaves; ++s) {
    bouncers_.push_back(std::make_unique<LeafBouncer>(plan, slave_share(whole_, s, materials), backend));
    build_s_.push_back(bouncers_.back()->begin_frame(0, counters_));
  }
}

SampledFrame SampledTrafficModel::measure(int frame) {
  const SampleWeights weights{sample_, std::uint64_t(photons_)};
  const auto& dev = plan_.physical.slave_device;
  const WireFormat format = wire_format_of(plan_);
  const std::size_t slaves = bouncers_.size();
  const KdTreeView tree = whole_.partition.view();
  for (auto& b : bouncers_) b->begin_frame(frame, counters_);

  SampledFrame out;
  out.sampled_photons = sample_;
  out.budget.emitted = std::uint64_t(photons_);
  using Bins = std::vector<std::vector<Photon>>;  // per slave, 0-based
  Bins pending(slaves);
  // Bins a photon into the slave of the next leaf along its ray, or counts it escaped; returns the
  // k-d nodes that took.
  const auto bin = [&](const Photon& p, bool fresh, Bins& into, std::uint64_t& escaped) {
    const std::uint64_t before = counters_.kd_nodes_visited;
    // By the ray the slave bounces after through_wire, as the physical cycle bins.
    const LeafEntry e = leaf_entered_on_arrival(tree, p, fresh, format, &counters_);
    const std::uint64_t w = weights.weight_of_id(p.id);
    if (e.leaf == kNoLeaf) {
      escaped += w;
      out.budget.escaped += w;
    } else {
      into[whole_.partition.leaves[e.leaf].slave].push_back(p);
    }
    return w * (counters_.kd_nodes_visited - before);
  };
  std::uint64_t escaped_at_emission = 0;
  for (std::uint64_t i = 0; i < sample_; ++i) {
    const Photon p = emit_photon(whole_.lights.view(), plan_.physical.seed, std::uint32_t(frame), weights.id(i));
    out.emit_kd_nodes += bin(p, true, pending, escaped_at_emission);
  }

  BounceBatch batch;
  for (;;) {
    if (std::all_of(pending.begin(), pending.end(), [](const auto& b) { return b.empty(); })) break;
    out.rounds.emplace_back(slaves);
    Bins next(slaves);
    for (std::size_t s = 0; s < slaves; ++s) {
      if (pending[s].empty()) continue;
      SampledStep& step = out.rounds.back()[s];
      const std::size_t count = pending[s].size();
      for (const Photon& p : pending[s]) step.photons_in += weights.weight_of_id(p.id);
      through_wire(pending[s], format, wire_, counters_);
      bouncers_[s]->bounce(pending[s], batch, counters_);
      through_wire(batch.left, format, wire_, counters_);
      const SlaveRoundReport& r = batch.report;
      const std::uint64_t terminal = r.absorbed + r.cut_at_limit + r.numerical;
      if (batch.left.size() + terminal != count && out.failure.empty())
        out.failure = "lost photons in the sample: slave " + std::to_string(s + 1) + " got " + std::to_string(count) +
                      " and accounted for " + std::to_string(batch.left.size() + terminal);
      for (const Photon& p : batch.left) step.photons_out += weights.weight_of_id(p.id);
      for (std::size_t h = 0; h < batch.stored; ++h) step.hits += weights.weight_of_id(batch.hits[h].photon_id);
      // The photons that ended here, split over the report's categories; floors keep the sum exact.
      if (terminal > 0) {
        const std::uint64_t ended = step.photons_in - step.photons_out;
        const std::uint64_t cut = r.cut_at_limit * ended / terminal, numerical = r.numerical * ended / terminal;
        out.budget.cut_at_limit += cut;
        out.budget.numerical += numerical;
        out.budget.absorbed += ended - cut - numerical;
      }
      const std::uint64_t bvh_nodes =
          step.photons_in == count
              ? batch.bvh_nodes
              : std::uint64_t(std::llround(double(batch.bvh_nodes) * double(step.photons_in) / double(count)));
      const std::uint64_t in_bytes = step.photons_in * photon_bytes(format);
      const std::uint64_t reply_bytes =
          step.photons_out * photon_bytes(format) + sizeof(SlaveRoundReport) + step.hits * hit_bytes(format);
      // The physical slave's charge (master_design.cpp), term for term.
      step.slave_compute_s = dev.to_device(in_bytes) + dev.launch(bvh_nodes, dev.bounce_bvh_nodes_per_s) +
                             dev.to_host(reply_bytes) +
                             plan_.costs.slave_element_s * double(step.photons_in + step.photons_out + step.hits);
      for (const Photon& p : batch.left) step.rebin_kd_nodes += bin(p, false, next, step.escaped_rebin);
      out.budget.hits_stored += step.hits;
    }
    pending.swap(next);
  }
  return out;
}

std::size_t SampledTrafficModel::memory_bytes() const {
  std::size_t b = held_bytes(whole_.scene.triangles) + held_bytes(whole_.scene.spheres) +
                  held_bytes(whole_.partition.nodes) + held_bytes(whole_.partition.leaves) +
                  held_bytes(whole_.partition.leaf_primitives);
  for (const auto& bouncer : bouncers_) b += bouncer->memory_bytes();
  return b;
}

}  // namespace gisim
