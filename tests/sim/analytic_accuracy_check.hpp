#pragma once
// The accuracy an analytic scenario must reach, checked on a run that has already been made (the
// shipped-scenario entry's corner cells, which for these 1-2 slave x 10,000-40,000 photon sweeps
// are every cell), so that one run serves both the golden comparison and this check.
#include "shipped_scenario_check.hpp"

#include <string>

namespace gisim::test {

// The shipped analytic scenarios whose error has a stated bound at 40,000 photons.
bool has_accuracy_bound(const std::string& scenario_name);

// Catch2 assertions on `run` of scenario `name`: the error is printed and written, within the
// bound at 40,000 photons, and the map products are there and consistent.
void check_analytic_accuracy(const std::string& name, const ShippedRun& run);

}  // namespace gisim::test
