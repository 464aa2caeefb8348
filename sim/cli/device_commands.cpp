// gisim calibrate-device and gisim kernels-info: the kernels' side of the front end.
#include "cli/commands.hpp"

#include "device_model.hpp"
#include "frontend/input/output_guard.hpp"
#include "kernels_info.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace gisim::cli {

void add_calibrate_device_command(CLI::App& app, Subcommands& out) {
  struct Request {
    std::string figures_path, out, source = "gpu", photon_scene;
  };
  auto q = std::make_shared<Request>();
  auto* c = app.add_subcommand("calibrate-device",
                               "Turn the figures of tests/gpu/check.sh (or bench_kernels) into a device model");
  c->add_option("FIGURES", q->figures_path, "figures JSON written by tests/gpu/check.sh")->required();
  c->add_option("--out", q->out, "device model JSON to write")->required();
  c->add_option("--source", q->source, "gpu: the GPU figures; cpu_twin: one CPU core")
      ->check(CLI::IsMember({"gpu", "cpu_twin"}));
  c->add_option("--photon-scene", q->photon_scene,
                "the figures' scene whose per-photon rates the model takes, e.g. the scene it will price "
                "(bench_kernels --scene); default cornell_mirror_glass, else the file's first scene");
  out.push_back({c, [q](const std::string&) {
                   check_outputs_apart_from_inputs(file_output(q->out, "--out"), {{q->figures_path, "FIGURES"}});
                   const auto model = kernels::calibrate_device(q->figures_path, q->out, q->source, q->photon_scene);
                   std::printf("%s: device model \"%s\" (%s) written from %s\n", q->out.c_str(), model.name.c_str(),
                               model.kind.c_str(), q->figures_path.c_str());
                   return kExitDone;
                 }});
}

void add_kernels_info_command(CLI::App& app, Subcommands& out) {
  auto device = std::make_shared<std::string>("auto");
  auto* c = app.add_subcommand("kernels-info", "Say which kernel back end a device choice picks here, and why");
  c->add_option("DEVICE", *device, "auto, cuda or cpu (cuda: exit 1 when unusable)")
      ->check(CLI::IsMember({"auto", "cuda", "cpu"}));
  out.push_back({c, [device](const std::string&) {
                   kernels::print_kernels_info(*device, std::cout);
                   return kExitDone;
                 }});
}

}  // namespace gisim::cli
