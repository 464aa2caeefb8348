#include "rank/traffic/photon_sample.hpp"

#include <algorithm>
#include <cmath>

namespace gisim {

namespace {

std::uint64_t scaled(std::uint64_t count, double weight) { return std::uint64_t(std::llround(double(count) * weight)); }

// The device as it prices `weight` times the work it is shown.
void scale_device(kernels::DeviceModel& device, double weight) {
  for (kernels::DeviceParameter* rate :
       {&device.emit_photons_per_s, &device.bin_photons_per_s, &device.bin_kd_nodes_per_s, &device.bounce_photons_per_s,
        &device.bounce_bvh_nodes_per_s, &device.h2d_bandwidth_Bps, &device.d2h_bandwidth_Bps})
    rate->value /= weight;  // a bandwidth of 0 (nothing to copy) stays 0
}

// The budget's terminal states scaled so that they still add up to the frame's photons: each
// rounded down, the rest handed one by one to the largest remainders.
void scale_budget(PhotonBudget& budget, std::uint64_t frame_photons, double weight) {
  std::uint64_t* states[] = {&budget.escaped, &budget.absorbed, &budget.cut_at_limit, &budget.numerical};
  double remainder[4];
  std::uint64_t total = 0;
  for (int i = 0; i < 4; ++i) {
    const double exact = double(*states[i]) * weight;
    *states[i] = std::uint64_t(std::floor(exact));
    remainder[i] = exact - double(*states[i]);
    total += *states[i];
  }
  int order[4] = {0, 1, 2, 3};
  std::stable_sort(order, order + 4, [&](int a, int b) { return remainder[a] > remainder[b]; });
  for (int k = 0; total < frame_photons && k < 4; ++k, ++total) *states[order[k]] += 1;
  budget.emitted = frame_photons;
  budget.hits_stored = scaled(budget.hits_stored, weight);
}

}  // namespace

std::int64_t sampled_photon_count(std::int64_t photons, double fraction) {
  return std::max<std::int64_t>(1, std::llround(double(photons) * fraction));
}

PhotonSample::PhotonSample(const RunPlan& plan, std::int64_t photons)
    : plan_(plan),
      sample_(plan.cycle.traffic == "sampled" ? sampled_photon_count(photons, plan.cycle.sample_fraction) : photons),
      weight_(double(photons) / double(sample_)) {
  if (!sampled()) return;
  scaled_ = std::make_unique<RunPlan>(plan);
  scale_device(scaled_->physical.master_device, weight_);
  scale_device(scaled_->physical.slave_device, weight_);
  scaled_->costs.master_element_s *= weight_;
  scaled_->costs.slave_element_s *= weight_;
}

void PhotonSample::scale_payloads(Channel& channel, const DesignFacts& facts) const {
  if (!sampled()) return;
  std::vector<int> tags;
  for (int offset : facts.payload_tags) tags.push_back(first_tag(facts) + offset);
  channel.scale_payloads(weight_, tags);
}

void PhotonSample::to_full_frame(FrameRecord& record) const {
  if (!sampled()) return;
  record.sampled_photons = std::uint64_t(sample_);
  const auto frame_photons = std::uint64_t(std::llround(double(sample_) * weight_));
  scale_budget(record.budget, frame_photons, weight_);
  for (std::uint64_t* count : {&record.photons_sent, &record.photons_returned, &record.hits_returned,
                               &record.photons_handed_between_slaves, &record.photons_resent})
    *count = scaled(*count, weight_);
  for (std::uint64_t& count : record.photons_left_partition) count = scaled(count, weight_);
}

}  // namespace gisim
