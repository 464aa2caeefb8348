// shared_run_plan: the ranks of one process read the run plan once and share that copy.
#include <catch2/catch.hpp>

#include "rank/shared_run_plan.hpp"
#include "sim_test_support.hpp"

#include <filesystem>
#include <stdexcept>

namespace {
gisim::RunPlan plan_of(int frames, int machines) {
  gisim::RunPlan plan;
  plan.cycle.frames = frames;
  plan.cells = {{machines, 1000}};
  return plan;
}
}  // namespace

TEST_CASE("the ranks of a process get one run plan read once from its file") {
  const std::string path = gisim::test::scratch_directory("shared_run_plan") + "/run_plan.json";
  gisim::write_run_plan(plan_of(3, 16), path);
  const gisim::RunPlan& first = gisim::shared_run_plan(path);
  CHECK(first.cycle.frames == 3);
  REQUIRE(first.cells.size() == 1);
  CHECK(first.cells[0].machines == 16);
  // Another rank asks: the same copy, not a second parse (the file is not read again).
  gisim::write_run_plan(plan_of(5, 32), path);
  const gisim::RunPlan& second = gisim::shared_run_plan(path);
  CHECK(&second == &first);
  CHECK(second.cycle.frames == 3);
}

TEST_CASE("a run plan that cannot be read is not kept: the next call reads the file again") {
  const std::string path = gisim::test::scratch_directory("shared_run_plan_missing") + "/run_plan.json";
  std::filesystem::remove(path);
  CHECK_THROWS_AS(gisim::shared_run_plan(path), std::exception);
  gisim::write_run_plan(plan_of(2, 4), path);
  CHECK(gisim::shared_run_plan(path).cycle.frames == 2);
}
