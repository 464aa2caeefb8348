#include "frontend/calibration/paper_fit.hpp"

#include "json_reader.hpp"

#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multimin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace gisim {

namespace {

// GSL objects owned for the scope of one call.
template <class T, void (*Free)(T*)>
struct GslFree {
  void operator()(T* p) const { Free(p); }
};
using Matrix = std::unique_ptr<gsl_matrix, GslFree<gsl_matrix, gsl_matrix_free>>;
using Vector = std::unique_ptr<gsl_vector, GslFree<gsl_vector, gsl_vector_free>>;
using LinearWorkspace =
    std::unique_ptr<gsl_multifit_linear_workspace, GslFree<gsl_multifit_linear_workspace, gsl_multifit_linear_free>>;
using Minimizer =
    std::unique_ptr<gsl_multimin_fminimizer, GslFree<gsl_multimin_fminimizer, gsl_multimin_fminimizer_free>>;

// One IRLS step: delta minimising sum_i w_i (J delta + r)_i^2 + lambda^2 |delta|^2 (GSL's SVD-based
// Tikhonov solve). The Levenberg damping lambda^2 = 1e-6 x the largest diagonal of J'WJ keeps the
// step finite when a parameter pinned at its bound (or two near-collinear ones) leaves a direction
// without information. jac[k][i] = d r_i / d x_k.
std::vector<double> weighted_least_squares_step(const std::vector<std::vector<double>>& jac,
                                                const std::vector<double>& r, const std::vector<double>& w) {
  const std::size_t n = r.size(), p = jac.size();
  Matrix x(gsl_matrix_alloc(n, p)), wx(gsl_matrix_alloc(n, p));
  Vector y(gsl_vector_alloc(n)), weights(gsl_vector_alloc(n)), wy(gsl_vector_alloc(n)), c(gsl_vector_alloc(p));
  double largest = 0;
  for (std::size_t k = 0; k < p; ++k) {
    double diagonal = 0;
    for (std::size_t i = 0; i < n; ++i) diagonal += w[i] * jac[k][i] * jac[k][i];
    largest = std::max(largest, diagonal);
  }
  for (std::size_t i = 0; i < n; ++i) {
    gsl_vector_set(y.get(), i, -r[i]);
    gsl_vector_set(weights.get(), i, w[i]);
    for (std::size_t k = 0; k < p; ++k) gsl_matrix_set(x.get(), i, k, jac[k][i]);
  }
  LinearWorkspace work(gsl_multifit_linear_alloc(n, p));
  double residual_norm = 0, solution_norm = 0;
  if (gsl_multifit_linear_applyW(x.get(), weights.get(), y.get(), wx.get(), wy.get()) ||
      gsl_multifit_linear_svd(wx.get(), work.get()) ||
      gsl_multifit_linear_solve(std::sqrt(1e-6 * largest + 1e-300), wx.get(), wy.get(), c.get(), &residual_norm,
                                &solution_norm, work.get()))
    throw std::runtime_error("calibration: the weighted least-squares step failed");
  std::vector<double> delta(p);
  for (std::size_t k = 0; k < p; ++k) delta[k] = gsl_vector_get(c.get(), k);
  return delta;
}

// Nelder-Mead (GSL's nmsimplex2) on f from x0, initial steps `step` in every coordinate, until at
// least `evaluations` calls of f. f may throw: the exception is carried past GSL's C frames.
std::vector<double> nelder_mead(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0,
                                double step, int evaluations) {
  struct Call {
    const std::function<double(const std::vector<double>&)>* f;
    int count = 0;
    std::exception_ptr error;
  } call{&f, 0, nullptr};
  gsl_multimin_function fn;
  fn.n = x0.size();
  fn.params = &call;
  fn.f = [](const gsl_vector* v, void* params) {
    auto* c = static_cast<Call*>(params);
    ++c->count;
    if (c->error) return 1e300;
    try {
      std::vector<double> x(v->size);
      for (std::size_t k = 0; k < x.size(); ++k) x[k] = gsl_vector_get(v, k);
      return (*c->f)(x);
    } catch (...) {
      c->error = std::current_exception();
      return 1e300;
    }
  };
  Vector start(gsl_vector_alloc(fn.n)), steps(gsl_vector_alloc(fn.n));
  for (std::size_t k = 0; k < fn.n; ++k) gsl_vector_set(start.get(), k, x0[k]);
  gsl_vector_set_all(steps.get(), step);
  Minimizer m(gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, fn.n));
  gsl_multimin_fminimizer_set(m.get(), &fn, start.get(), steps.get());
  while (call.count < evaluations && !call.error)
    if (gsl_multimin_fminimizer_iterate(m.get()) != GSL_SUCCESS) break;
  if (call.error) std::rethrow_exception(call.error);
  for (std::size_t k = 0; k < fn.n; ++k) x0[k] = gsl_vector_get(gsl_multimin_fminimizer_x(m.get()), k);
  return x0;
}

// A prior as the report and the origin show it: %g keeps 2e-07 from reading "0.000000".
std::string shown_value(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The spec of a parameter the model carries (its kind's, or its oversubscription block's), or null.
const ParameterSpec* fittable_spec(const PlatformModel& m, const std::string& name) {
  for (const auto& s : parameter_specs(m.kind))
    if (name == s.name) return &s;
  if (m.has_oversubscription)
    for (const auto& s : oversubscription_parameter_specs(m.kind))
      if (name == s.name) return &s;
  return nullptr;
}

class Evaluator {
 public:
  Evaluator(const CalibrationOptions& o, PlatformModel prior)
      : options_(o), model_(std::move(prior)), paper_(load_paper_table(o.table6_file)) {
    for (const auto& name : o.fitted)
      if (!fittable_spec(model_, name))
        throw InputError("calibrate: \"" + name + "\" is not a parameter of " + model_.file);
  }

  // Simulated mean frame ms for the cells of `rows`, laid out like the paper's table.
  PaperTable simulate(const std::vector<double>& log_values, RowSet rows, int frames) {
    PlatformModel m = with_values(log_values);
    RunPlan plan;
    plan.cycle = options_.cycle;
    plan.cycle.frames = frames;
    plan.costs = m.host_costs();
    PaperTable layout = paper_;
    layout.photons.clear();
    layout.values.clear();
    for (std::size_t r = 0; r < paper_.photons.size(); ++r) {
      if (!row_in_set(paper_.photons[r], rows)) continue;
      layout.photons.push_back(paper_.photons[r]);
      layout.values.push_back(paper_.values[r]);
      for (int machines : paper_.machines) plan.cells.push_back(Cell{machines, paper_.photons[r]});
    }
    ++runs_;
    const auto launch = launch_cycle(plan, m, options_.scratch_directory, Backend::Smpi);
    return table_from_cells(summarise_cells(launch.frames), layout, TableMetric::MeanMs);
  }

  std::vector<double> residuals(const std::vector<double>& log_values) {
    const PaperTable sim = simulate(log_values, RowSet::Even, 1);
    std::vector<double> r;
    for (std::size_t i = 0; i < sim.values.size(); ++i)
      for (std::size_t c = 0; c < sim.values[i].size(); ++c)
        r.push_back((sim.values[i][c] - fitted_paper_value(sim.photons[i], c)) / fitted_paper_value(sim.photons[i], c));
    return r;
  }

  PlatformModel with_values(const std::vector<double>& log_values) const {
    PlatformModel m = model_;
    for (std::size_t i = 0; i < options_.fitted.size(); ++i) {
      const auto& name = options_.fitted[i];
      double v = std::exp(log_values[i]);
      const ParameterSpec* s = fittable_spec(m, name);
      v = std::min(std::max(v, s->lo > 0 ? s->lo : 1e-15), s->hi);
      m.parameters[name].value = v;
    }
    return m;
  }

  std::vector<double> initial_log_values() const {
    std::vector<double> x;
    for (const auto& name : options_.fitted) {
      const double v = model_.value(name);
      if (!(v > 0)) throw InputError(model_.file + ": parameters." + name + ".value: must be > 0 to be fitted");
      x.push_back(std::log(v));
    }
    return x;
  }

  int runs() const { return runs_; }
  const PaperTable& paper() const { return paper_; }

 private:
  double fitted_paper_value(std::int64_t photons, std::size_t column) const {
    for (std::size_t r = 0; r < paper_.photons.size(); ++r)
      if (paper_.photons[r] == photons) return paper_.values[r][column];
    throw std::logic_error("calibration: row not in paper table");
  }

  const CalibrationOptions& options_;
  PlatformModel model_;
  PaperTable paper_;
  int runs_ = 0;
};

double mean_abs(const std::vector<double>& r) {
  double s = 0;
  for (double x : r) s += std::fabs(x);
  return s / double(r.size());
}

}  // namespace

CalibrationResult calibrate_platform(const CalibrationOptions& options, const ProgressCallback& progress) {
  // At most 5: the bound on the paper-table fit (four network and cost parameters, and the
  // oversubscription model's poll slice).
  if (options.fitted.empty() || options.fitted.size() > 5)
    throw InputError("calibrate: fit between 1 and 5 parameters, got " + std::to_string(options.fitted.size()));
  const auto start = std::chrono::steady_clock::now();
  const PlatformModel prior = load_platform_model(options.platform_file);
  Evaluator eval(options, prior);
  CalibrationResult result;

  std::vector<double> x = eval.initial_log_values();
  std::vector<double> r = eval.residuals(x);
  double objective = mean_abs(r);
  auto record = [&](int it) {
    std::vector<double> values;
    for (double lx : x) values.push_back(std::exp(lx));
    result.history.push_back({it, objective, values});
  };
  record(0);
  const std::size_t p = x.size();
  const double step = std::log(1.05);
  for (int it = 1; it <= options.max_iterations; ++it) {
    if (progress) progress(std::size_t(it), std::size_t(options.max_iterations));
    std::vector<std::vector<double>> jac(p);
    for (std::size_t k = 0; k < p; ++k) {
      std::vector<double> xk = x;
      xk[k] += step;
      const auto rk = eval.residuals(xk);
      jac[k].resize(r.size());
      for (std::size_t i = 0; i < r.size(); ++i) jac[k][i] = (rk[i] - r[i]) / step;
    }
    // IRLS weights for an L1 objective; the floor keeps near-zero residuals from dominating.
    std::vector<double> w(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) w[i] = 1.0 / std::max(std::fabs(r[i]), 0.005);
    const std::vector<double> delta = weighted_least_squares_step(jac, r, w);
    bool improved = false;
    for (double scale = 1.0; scale >= 1.0 / 16; scale /= 2) {
      std::vector<double> xt = x;
      for (std::size_t k = 0; k < p; ++k) xt[k] += scale * std::max(-2.0, std::min(2.0, delta[k]));
      const auto rt = eval.residuals(xt);
      const double ot = mean_abs(rt);
      if (ot < objective) {
        improved = objective - ot > 1e-5;
        x = xt;
        r = rt;
        objective = ot;
        break;
      }
    }
    record(it);
    if (!improved) break;
  }
  if (options.polish_median_evaluations > 0) {
    // Nelder-Mead on the median |relative error| of the fitted rows, from the IRLS optimum: the
    // goal is stated as a median, which IRLS only approximates.
    auto median_of = [&](const std::vector<double>& xt) {
      std::vector<double> a;
      for (double v : eval.residuals(xt)) a.push_back(std::fabs(v));
      return percentile(a, 50);
    };
    x = nelder_mead(median_of, x, 0.1, options.polish_median_evaluations);
    objective = mean_abs(eval.residuals(x));
    record(int(result.history.size()));
  }

  result.model = eval.with_values(x);
  result.model.description = "Calibrated by `gisim calibrate` from " +
                             std::filesystem::path(prior.file).filename().string() + ": " + prior.description;
  for (const auto& name : options.fitted)
    result.model.parameters[name].origin =
        "fitted by `gisim calibrate` to the even-photon rows of the paper's Table 6 (IRLS on |relative error|); "
        "prior " +
        shown_value(prior.value(name)) + " from " + std::filesystem::path(prior.file).filename().string() +
        (options.report_file.empty() ? std::string() : "; fit report " + options.report_file);
  result.simulated_ms = eval.simulate(x, RowSet::All, 1);
  result.paper_ms = eval.paper();
  result.paper_fps = load_paper_table(options.table5_file);
  result.simulated_fps = result.simulated_ms;
  for (auto& row : result.simulated_fps.values)
    for (double& v : row) v = 1e3 / v;
  result.simulator_runs = eval.runs();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::string calibration_report_markdown(const CalibrationOptions& o, const CalibrationResult& res,
                                        const PlatformModel& prior) {
  auto shown = [&](const std::string& p) {
    if (o.display_root.empty() || p.rfind(o.display_root, 0) != 0) return p;
    return std::filesystem::path(p).lexically_relative(o.display_root).string();
  };
  std::ostringstream s;
  s << "# Calibration of " << shown(prior.file) << "\n\n"
    << "Command: `gisim calibrate --fit ";
  for (std::size_t i = 0; i < o.fitted.size(); ++i) s << (i ? "," : "") << o.fitted[i];
  s << " --iterations " << o.max_iterations << " --polish-median " << o.polish_median_evaluations
    << "` (build/sim/gisim, from the repository root).\n\n"
    << "Fitted to the even-photon rows of " << shown(o.table6_file) << " (mean ms per frame); odd rows and "
    << shown(o.table5_file) << " are held out. Objective: mean |relative error| of the simulated mean frame time "
    << "(simulated clock) over the fitted cells; IRLS in log-parameter space, then "
    << (o.polish_median_evaluations > 0
            ? "Nelder-Mead on the median |relative error| of the fitted cells (the goal's own "
              "statistic; last iteration row). "
            : "no polish. ")
    << "" << res.simulator_runs << " simulator runs, " << std::fixed << std::setprecision(1) << res.wall_s
    << " s wall.\n\n"
    << "## Parameters\n\n| parameter | unit | prior | fitted |\n|---|---|---:|---:|\n";
  for (const auto& name : o.fitted)
    s << "| " << name << " | " << prior.parameters.at(name).unit << " | " << std::scientific << std::setprecision(4)
      << prior.value(name) << " | " << res.model.value(name) << " |\n";
  s << "\n## Iterations\n\n| iteration | objective (mean abs rel error, fitted rows) |\n|---:|---:|\n";
  for (const auto& h : res.history)
    s << "| " << h.iteration << " | " << std::fixed << std::setprecision(4) << h.objective << " |\n";
  const PaperTable e6 = relative_error(res.simulated_ms, res.paper_ms);
  const PaperTable e5 = relative_error(res.simulated_fps, res.paper_fps);
  s << "\n## Errors of the calibrated model\n\n| table | rows | cells | median abs rel error | 90th percentile | max "
       "|\n"
       "|---|---|---:|---:|---:|---:|\n";
  for (auto [label, e] : {std::pair<const char*, const PaperTable*>{"Table 6 (ms)", &e6}, {"Table 5 (FPS)", &e5}})
    for (auto [rows_label, rows] : {std::pair{"all", RowSet::All}, std::pair{"even (fitted)", RowSet::Even},
                                    std::pair{"odd (held out)", RowSet::Odd}}) {
      const auto st = error_stats(*e, rows);
      s << "| " << label << " | " << rows_label << " | " << st.cells << " | " << std::setprecision(1) << st.median * 100
        << "% | " << st.p90 * 100 << "% | " << st.max * 100 << "% |\n";
    }
  return s.str();
}

}  // namespace gisim
