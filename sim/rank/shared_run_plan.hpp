#pragma once
// The run plan as the ranks of one process hold it. Under SMPI every rank lives in the one
// simulation process (-no-privatize): parsing and keeping a copy each cost a parse and a plan's
// memory per rank, tens of thousands of times. The plan never changes once written, so the ranks of
// a process share one copy, read by the first rank that asks. Under MPICH each process is one rank
// and reads its own.
#include "common/run_plan.hpp"

#include <string>

namespace gisim {

// The plan at `path`, read once per process; throws as read_run_plan does (and reads again on the
// next call after a failure).
const RunPlan& shared_run_plan(const std::string& path);

}  // namespace gisim
