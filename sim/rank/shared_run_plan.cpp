#include "rank/shared_run_plan.hpp"

#include <map>
#include <memory>
#include <mutex>

namespace gisim {

const RunPlan& shared_run_plan(const std::string& path) {
  // Deliberately shared by every rank of the process: read-only after it is filled in.
  static std::mutex guard;
  static std::map<std::string, std::unique_ptr<const RunPlan>> plans;
  const std::lock_guard<std::mutex> lock(guard);
  auto& plan = plans[path];
  if (!plan) plan = std::make_unique<const RunPlan>(read_run_plan(path));
  return *plan;
}

}  // namespace gisim
