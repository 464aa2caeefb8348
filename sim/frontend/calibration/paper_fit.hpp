#pragma once
// `gisim calibrate`: fits at most five physical parameters of a platform model to the even-photon
// rows of the paper's Table 6 by running the simulator itself, so that the odd rows (and Table 5)
// stay held out as a test of the model.
//
// Method: the parameters are fitted in log space (they are positive and span decades).
// Objective: mean |relative error| of the simulated mean frame time over the fitted cells (an L1
// fit, robust to the paper's outlier cells such as 589 ms at 8 machines x 10,000 photons).
// Minimised by iteratively reweighted least squares on a finite-difference Jacobian with a
// backtracking line search, optionally polished by Nelder-Mead on the median error of the fitted
// rows (the statistic the goal is stated in). The numerics are GSL's: each step's damped weighted least
// squares by SVD (gsl_multifit_linear_solve), Nelder-Mead by gsl_multimin's nmsimplex2. Worst-case traffic repeats exactly from frame to frame, so each
// evaluation simulates one frame per cell.
#include "frontend/analysis/paper_table.hpp"
#include "frontend/input/platform_model.hpp"
#include "frontend/launch/launcher.hpp"

#include <string>
#include <vector>

namespace gisim {

struct CalibrationOptions {
  std::string platform_file;        // prior model: parameter values are the starting point
  std::string table6_file;          // paper's mean ms per frame
  std::string table5_file;          // paper's FPS (reported, never fitted)
  std::vector<std::string> fitted;  // names of the parameters to fit (1 to 5)
  CycleParameters cycle;            // the paper's cycle: worst case, bounce depth 3
  int max_iterations = 15;
  int polish_median_evaluations = 0;  // > 0: Nelder-Mead on the median error after IRLS, this many runs
  std::string scratch_directory;
  std::string report_file;   // named in the fitted parameters' origin
  std::string display_root;  // paths under it are shown relative to it in the report
};

struct CalibrationStep {
  int iteration;
  double objective;  // mean |relative error| on the fitted rows
  std::vector<double> values;
};

struct CalibrationResult {
  PlatformModel model;  // the prior with fitted values and their origin
  std::vector<CalibrationStep> history;
  int simulator_runs = 0;
  double wall_s = 0;
  PaperTable simulated_ms, simulated_fps, paper_ms, paper_fps;
};

CalibrationResult calibrate_platform(const CalibrationOptions& options, const ProgressCallback& progress = {});

std::string calibration_report_markdown(const CalibrationOptions& options, const CalibrationResult& result,
                                        const PlatformModel& prior);

}  // namespace gisim
