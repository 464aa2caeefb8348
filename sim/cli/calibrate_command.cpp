// gisim calibrate: fit up to five platform parameters to the even-photon rows of the paper's Table 6.
// Inputs default to gisim's data; outputs to results/runs/ under the current folder, so a calibration
// never replaces a committed file unless --out/--report name it.
#include "cli/commands.hpp"

#include "frontend/calibration/paper_fit.hpp"
#include "frontend/input/install_paths.hpp"
#include "frontend/input/output_guard.hpp"
#include "frontend/input/platform_model.hpp"
#include "frontend/input/result_folder.hpp"
#include "frontend/launch/progress_display.hpp"

#include <iostream>
#include <memory>

namespace gisim::cli {
namespace {

struct CalibrateRequest {
  CalibrationOptions options;
  std::string out = "results/runs/calibration/vm_alpha_calibrated.json";
  std::string report = "results/runs/calibration/vm_alpha_fit.md";
};

// Inputs the user did not name come from gisim's data folder; the report then names them relative to it.
void default_inputs_to_data(CalibrationOptions& options) {
  const std::pair<std::string*, const char*> defaults[] = {{&options.platform_file, "/platforms/vm_alpha.json"},
                                                           {&options.table6_file, "/scenarios/paper/table6_ms.csv"},
                                                           {&options.table5_file, "/scenarios/paper/table5_fps.csv"}};
  for (const auto& [input, in_data] : defaults)
    if (input->empty()) {
      options.display_root = data_directory();
      *input = options.display_root + in_data;
    }
}

int calibrate_command(CalibrateRequest q) {
  default_inputs_to_data(q.options);
  std::vector<NamedPath> outputs = file_output(q.out, "--out");
  for (auto& written : {file_output(q.report, "--report"), folder_output(q.out + ".work", "--out")})
    outputs.insert(outputs.end(), written.begin(), written.end());
  check_outputs_apart_from_inputs(outputs, {{q.options.platform_file, "--platform"},
                                            {q.options.table6_file, "--table6"},
                                            {q.options.table5_file, "--table5"}});
  q.options.scratch_directory = q.out + ".work";
  make_gisim_folder(q.options.scratch_directory);
  q.options.report_file = q.report;
  ProgressDisplay display("gisim calibrate: iterations");
  const auto result = calibrate_platform(q.options, [&](std::size_t d, std::size_t t) { display.update(d, t); });
  display.finish();
  remove_gisim_folder(q.options.scratch_directory);
  const PlatformModel prior = load_platform_model(q.options.platform_file);
  const std::string md = calibration_report_markdown(q.options, result, prior);
  save_platform_model(result.model, q.out);
  write_text_atomically(q.report, md);
  std::cout << md << "\nCalibrated platform: " << q.out << "\nFit report: " << q.report << "\n";
  return kExitDone;
}

}  // namespace

void add_calibrate_command(CLI::App& app, Subcommands& out) {
  auto q = std::make_shared<CalibrateRequest>();
  CalibrationOptions& cal = q->options;
  cal.fitted = {"master_message_overhead", "bridge_latency", "bridge_bandwidth", "master_element_cost"};
  cal.polish_median_evaluations = 120;
  auto* calibrate = app.add_subcommand(
      "calibrate", "Fit up to five platform parameters to the even-photon rows of the paper's Table 6");
  calibrate->add_option("--platform", cal.platform_file,
                        "prior platform model (default: platforms/vm_alpha.json in gisim's data)");
  calibrate->add_option("--table6", cal.table6_file,
                        "paper's Table 6 (ms per frame) CSV (default: scenarios/paper/table6_ms.csv in gisim's data)");
  calibrate->add_option(
      "--table5", cal.table5_file,
      "paper's Table 5 (FPS) CSV, reported only (default: scenarios/paper/table5_fps.csv in gisim's data)");
  calibrate
      ->add_option("--fit", cal.fitted,
                   "parameters to fit (1 to 5; poll_slice needs the platform's oversubscription block)")
      ->delimiter(',')
      ->capture_default_str();
  calibrate->add_option("--out", q->out, "calibrated platform model to write")->capture_default_str();
  calibrate->add_option("--report", q->report, "fit report (Markdown) to write")->capture_default_str();
  calibrate->add_option("--iterations", cal.max_iterations, "maximum IRLS iterations")->check(CLI::Range(1, 100));
  calibrate
      ->add_option("--polish-median", cal.polish_median_evaluations,
                   "then up to this many simulator runs of Nelder-Mead on the median error (0: none)")
      ->check(CLI::Range(0, 2000));
  out.push_back({calibrate, [q](const std::string&) { return calibrate_command(*q); }});
}

}  // namespace gisim::cli
