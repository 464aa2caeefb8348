#pragma once
// Device models for the frame-cycle simulation, and their calibration from measured figures.
//
// Figures file (written by bench_kernels, run by tests/gpu/check.sh), read strictly:
//   { "schema": "gisim-kernel-figures/1", "device": "<GPU name or none>", "host": "...",
//     "date": "<ISO 8601 UTC>", "clock": "wall", "notes": "...",
//     "link": { "kernel_launch_latency_s": F, "h2d_bandwidth_Bps": F, "d2h_bandwidth_Bps": F },  (GPU only)
//     "scenes": [ { "name": "...", "triangles": N, "spheres": N, "photons": N, "max_bounces": N, "leaves": N,
//                   "results": { "gpu": R (GPU only), "cpu_twin": R, "plain_core": R },
//                   "twin_over_plain_time": { "emit": x, "bin": x, "bounce": x, "lbvh": x } } ] }
//   where F = {"value": number > 0, "unit": "<the unit>"} and R holds the F figures
//   emit_photons_per_s, bin_photons_per_s, bin_kd_nodes_per_s, bounce_photons_per_s,
//   bounce_bvh_nodes_per_s, lbvh_build_primitives_per_s, and lbvh_build_s (one build, s).
//
// Device model file (platforms/devices/*.json), every parameter {value, unit, origin}:
//   { "kind": "gpu" | "cpu_core", "name": "...", "description": "...",
//     "parameters": { kernel_launch_latency_s [s], emit_photons_per_s, bin_photons_per_s,
//       bin_kd_nodes_per_s, bounce_photons_per_s, bounce_bvh_nodes_per_s [1/s each],
//       lbvh_build_primitives_per_s [primitives/s], h2d_bandwidth_Bps, d2h_bandwidth_Bps [B/s] } }
// A cpu_core has no launch and no link: latency and bandwidths are 0, meaning "nothing charged".
// Throughput per photon figures are those of the Cornell box with spheres; per node figures let a
// model charge the counted work (WorkCounters) of any scene.
//
// This is the one home of device models: the scenario's files, the run plan the front end hands to
// the frame cycle, and the cycle's charging all use this type and this reader (one range per rate).
#include "json_reader.hpp"

#include <cstdint>
#include <string>

namespace gisim::kernels {

struct DeviceParameter {
  double value = 0;
  std::string unit;
  std::string origin;
};

struct DeviceModel {
  std::string kind;  // "gpu" or "cpu_core"
  std::string name;
  std::string description;
  DeviceParameter kernel_launch_latency_s, emit_photons_per_s, bin_photons_per_s, bin_kd_nodes_per_s,
      bounce_photons_per_s, bounce_bvh_nodes_per_s, lbvh_build_primitives_per_s, h2d_bandwidth_Bps, d2h_bandwidth_Bps;

  // What the frame cycle charges, in seconds. A batch of n items in one launch costs launch latency
  // + n / rate: throughput at full occupancy, which flatters a GPU on small batches; the launch
  // latency is what penalises them. Copies of photon buffers at the link's bandwidths (0: nothing
  // to copy, as on a CPU core).
  double launch(std::uint64_t items, const DeviceParameter& rate) const {
    return items == 0 ? 0.0 : kernel_launch_latency_s.value + double(items) / rate.value;
  }
  double to_device(std::uint64_t bytes) const {
    return h2d_bandwidth_Bps.value > 0 ? double(bytes) / h2d_bandwidth_Bps.value : 0.0;
  }
  double to_host(std::uint64_t bytes) const {
    return d2h_bandwidth_Bps.value > 0 ? double(bytes) / d2h_bandwidth_Bps.value : 0.0;
  }
};

// The model as JSON (the device model file's format above), and read back strictly from an object
// (InputError naming the file, the key path and the allowed range).
nlohmann::json device_model_json(const DeviceModel& model);
DeviceModel device_model_from_json(const JsonObjectReader& root);

// Reads a figures file strictly (gisim::InputError naming file, key path and allowed range for a
// malformed file, a missing or unknown key, a non-positive figure). source "gpu": the GPU figures
// (fails when the file has none); "cpu_twin": one CPU core running the twins. photon_scene: the
// scene whose per-photon rates the model takes (the scene it will price); empty: the Cornell box
// with spheres when the file has it, else its first scene. A name the file lacks is an InputError.
DeviceModel device_model_from_figures(const std::string& figures_path, const std::string& source = "gpu",
                                      const std::string& photon_scene = "");

// Writes the model as JSON (the format above). Throws std::runtime_error when the file cannot be written.
void write_device_model(const DeviceModel& model, const std::string& path);

// Reads a device model file strictly (InputError as above).
DeviceModel load_device_model(const std::string& path);

// `gisim calibrate-device FIGURES.json OUT.json`: both of the above; returns the model written.
DeviceModel calibrate_device(const std::string& figures_path, const std::string& model_path,
                             const std::string& source = "gpu", const std::string& photon_scene = "");

}  // namespace gisim::kernels
