// The same frame-cycle sources built against MPICH run for real (mpiexec -n 3) and move exactly
// the messages and bytes that the simulation of the same plan moves.
#include <catch2/catch.hpp>

#include "frontend/launch/launcher.hpp"
#include "sim_test_support.hpp"

using namespace gisim;

TEST_CASE("MPICH run of a small frame cycle matches the simulation's message and byte counts") {
  RunPlan plan;
  plan.cycle.bounce_limit = 3;
  plan.cycle.frames = 3;
  plan.cells = {{2, 1000}, {2, 5001}, {1, 20000}};
  const PlatformModel platform = test::vm_platform(1e8, 5e-5, 3);
  plan.costs = platform.host_costs();
  const auto real = launch_cycle(plan, platform, test::scratch_directory("mpich_real"), Backend::Mpich).frames;
  const auto simulated = launch_cycle(plan, platform, test::scratch_directory("mpich_sim"), Backend::Smpi).frames;
  REQUIRE(real.size() == simulated.size());
  REQUIRE(real.size() == 9);
  for (std::size_t i = 0; i < real.size(); ++i) {
    INFO("frame record " << i);
    CHECK(real[i].clock == "wall");
    CHECK(simulated[i].clock == "simulated");
    CHECK(real[i].master_messages_sent == simulated[i].master_messages_sent);
    CHECK(real[i].master_messages_received == simulated[i].master_messages_received);
    CHECK(real[i].master_bytes_sent == simulated[i].master_bytes_sent);
    CHECK(real[i].master_bytes_received == simulated[i].master_bytes_received);
    CHECK(real[i].elements_moved() == simulated[i].elements_moved());
    CHECK(real[i].frame_s > 0);
  }
}
