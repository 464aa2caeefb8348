// Issue 11: every sweep's outputs carry a scaling analysis — speedup and efficiency against one
// slave, the optimum slave count per photon count, Amdahl and Gustafson serial fractions.
#include <catch2/catch.hpp>

#include "frontend/analysis/scaling_analysis.hpp"
#include "sim_test_support.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

using namespace gisim;

namespace {

CellSummary cell(int machines, std::int64_t photons, double mean_ms) {
  CellSummary c;
  c.machines = machines;
  c.photons = photons;
  c.mean_ms = mean_ms;
  c.clock = "simulated";
  return c;
}

std::vector<std::map<std::string, std::string>> csv_records(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::istringstream h(line);
    for (std::string f; std::getline(h, f, ',');) header.push_back(f);
  }
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::map<std::string, std::string> row;
    std::size_t i = 0;
    for (std::string f; std::getline(l, f, ',') && i < header.size(); ++i) row[header[i]] = f;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("serial fractions are recovered from speedups that follow Amdahl and Gustafson exactly") {
  const double s = 0.2, t1 = 100.0;
  std::vector<CellSummary> amdahl, gustafson;
  for (int m : {1, 2, 4, 8, 16, 64}) {
    amdahl.push_back(cell(m, 1000, t1 * (s + (1 - s) / m)));
    gustafson.push_back(cell(m, 1000, t1 / (m - s * (m - 1))));
  }
  const auto a = analyse_scaling(amdahl);
  REQUIRE(a.counts.size() == 1);
  CHECK(a.counts[0].amdahl.serial_fraction == Approx(s).epsilon(1e-12));
  CHECK(a.counts[0].amdahl.rms_relative_error == Approx(0).margin(1e-12));
  CHECK(a.counts[0].points == 5);
  CHECK(a.counts[0].optimum_slaves == 64);
  for (const auto& p : a.points) CHECK(p.speedup == Approx(1 / (s + (1 - s) / p.slaves)));
  for (const auto& p : a.points) CHECK(p.efficiency == Approx(p.speedup / p.slaves));
  for (const auto& p : a.points)
    if (p.slaves > 1) CHECK(p.karp_flatt == Approx(s));  // Karp-Flatt is Amdahl's s, point by point
  const auto g = analyse_scaling(gustafson);
  CHECK(g.counts[0].gustafson.serial_fraction == Approx(s).epsilon(1e-12));
  CHECK(g.counts[0].gustafson.rms_relative_error == Approx(0).margin(1e-12));
  CHECK(g.counts[0].amdahl.rms_relative_error > 0.05);  // the other law does not fit these
}

TEST_CASE("a fit needs three points beyond the baseline and a serial fraction between 0 and 1") {
  // Two slave counts beyond the baseline: a one-parameter fit would meet them, so none is reported.
  const auto few = analyse_scaling({cell(1, 1000, 100), cell(2, 1000, 60), cell(4, 1000, 40)});
  REQUIRE(few.counts.size() == 1);
  CHECK(std::isnan(few.counts[0].amdahl.serial_fraction));
  CHECK(std::isnan(few.counts[0].gustafson.serial_fraction));
  CHECK(few.counts[0].amdahl.verdict.rfind("too few points (2 ", 0) == 0);
  CHECK_FALSE(few.counts[0].amdahl.applies());
  // More slaves slow the frame down: the fitted Amdahl fraction is far above 1, which is no share.
  const auto slower = analyse_scaling({cell(1, 1000, 10), cell(2, 1000, 40), cell(4, 1000, 90), cell(8, 1000, 200)});
  CHECK(std::isnan(slower.counts[0].amdahl.serial_fraction));
  CHECK(std::isnan(slower.counts[0].amdahl.standard_error));
  CHECK(slower.counts[0].amdahl.verdict.rfind("the law does not apply", 0) == 0);
  const std::string csv = scaling_fits_csv(slower);
  CHECK(csv.find(",amdahl_fit,amdahl_serial_fraction,") != std::string::npos);
  // No comma in a verdict: the field needs no quoting, so a plain split on ',' (cut, awk) reads it.
  CHECK(csv.find(",the law does not apply (no serial fraction from 0 to 1 fits these speedups),,,,") !=
        std::string::npos);
}

TEST_CASE("the optimum is the fastest cell, and without a 1-slave cell the baseline is named") {
  // A non-monotonic curve, as the worst case on Gigabit gives: fastest at 4 slaves.
  const auto a = analyse_scaling({cell(2, 500, 80), cell(4, 500, 50), cell(8, 500, 60), cell(16, 500, 90)});
  REQUIRE(a.counts.size() == 1);
  CHECK(a.counts[0].optimum_slaves == 4);
  CHECK(a.counts[0].baseline_slaves == 2);
  CHECK(a.counts[0].optimum_speedup == Approx(80.0 / 50.0));
  CHECK(a.points[1].efficiency == Approx((80.0 / 50.0) / 2.0));
  const std::string csv = scaling_csv(a);
  CHECK(csv.rfind("photons,slaves,baseline_slaves,clock,mean_frame_ms,speedup,efficiency,", 0) == 0);
  CHECK(csv.find("\n500,2,2,simulated,80,1,1,\n") != std::string::npos);  // no Karp-Flatt at the baseline
}

TEST_CASE("a small sweep writes scaling.csv and scaling_fits.csv that agree with cells.csv and no SVG") {
  const std::string dir = test::scratch_directory("scaling_outputs");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("scaling_small", test::source_path("platforms/gigabit_cluster.json"),
                                             "[1, 2, 4, 16]", "[1000, 20000]", 1, 3, "out"));
  const auto r = test::run_command(test::gisim_binary() + " run " + dir + "/s.json --output " + dir + "/out");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::map<std::pair<std::string, std::string>, double> ms;  // (photons, machines) -> mean ms
  for (const auto& c : csv_records(test::read_file(dir + "/out/cells.csv")))
    ms[{c.at("photons"), c.at("machines")}] = std::stod(c.at("mean_frame_ms"));
  const auto rows = csv_records(test::read_file(dir + "/out/scaling.csv"));
  REQUIRE(rows.size() == 8);
  for (const auto& row : rows) {
    INFO(row.at("photons") << " photons, " << row.at("slaves") << " slaves");
    const double t1 = ms.at({row.at("photons"), "1"}), tm = ms.at({row.at("photons"), row.at("slaves")});
    CHECK(std::stod(row.at("speedup")) == Approx(t1 / tm).epsilon(1e-7));
    CHECK(std::stod(row.at("efficiency")) == Approx(t1 / tm / std::stod(row.at("slaves"))).epsilon(1e-7));
  }
  const auto fits = csv_records(test::read_file(dir + "/out/scaling_fits.csv"));
  REQUIRE(fits.size() == 2);
  for (const auto& f : fits) {
    INFO(f.at("photons") << " photons");
    std::string fastest;
    double best = 1e300;
    for (const char* m : {"1", "2", "4", "16"})
      if (ms.at({f.at("photons"), m}) < best) best = ms.at({f.at("photons"), m}), fastest = m;
    CHECK(f.at("optimum_slaves") == fastest);
    CHECK(f.at("points") == "3");
    for (const char* law : {"amdahl", "gustafson"}) {
      INFO(law);
      const std::string verdict = f.at(std::string(law) + "_fit"), s = f.at(std::string(law) + "_serial_fraction");
      if (verdict == "fitted") {
        REQUIRE_FALSE(s.empty());
        CHECK(std::stod(s) >= 0.0);
        CHECK(std::stod(s) <= 1.0);
      } else {
        CHECK(verdict.rfind("the law does not apply", 0) == 0);
        CHECK(s.empty());
      }
    }
  }
  CHECK_FALSE(std::filesystem::exists(dir + "/out/scaling.svg"));  // the plots are the plotting module's
}
