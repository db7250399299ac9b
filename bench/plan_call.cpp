// The cost of one GraspPlanner::plan call from C++, for bench/python_overhead.py to set the Python
// module's call beside: human20 on the mug, one chain on one thread, targets on a1 and x (σ 0.5), a
// fixed step limit (the same work on every call, and the same grasps through Python). Prints one line:
// "plan_call steps=S reps=N median_us=M p10_us=A p90_us=B outside_us=O grasps=G", O the median time of
// the call outside the planner's own clock (PlanResult::seconds): what a binding adds is measured on it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

using namespace eigengrasp;

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 500;
  const int reps = argc > 2 ? std::atoi(argv[2]) : 200;
  if (steps < 1 || reps < 1) return 2;
  const HandModel hand = HandModel::load(resolveHandFile("human20"));
  const auto mug = std::make_shared<const Mesh>(loadMesh(resolveObjectFile("mug")).mesh);
  PlannerOptions o;
  o.threads = 1, o.chains = 1, o.seed = 1, o.max_grasps = 10;
  const GraspPlanner planner(hand, mug, o);
  const std::vector<PlannerTarget> targets = {{"a1", 0.5, 0.5}, {"x", 0.0, 0.5}};
  std::vector<double> us, outside;  // the call, and what of it lies outside the planner's own clock (PlanResult::seconds)
  std::size_t grasps = 0;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    // The Python binding's condition: budget, max_grasps, step limit.
    const PlanResult res = planner.plan(targets, TerminationCondition::timeBudget(60.0) || TerminationCondition::solutions(o.max_grasps) ||
                                                     TerminationCondition::stepLimit(steps));
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    outside.push_back(us.back() - 1e6 * res.seconds);
    grasps = res.grasps.size();
  }
  auto q = [](std::vector<double> v, double f) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(f * static_cast<double>(v.size())))];
  };
  std::printf("plan_call steps=%ld reps=%d median_us=%.1f p10_us=%.1f p90_us=%.1f outside_us=%.2f grasps=%zu\n", steps, reps, q(us, 0.5), q(us, 0.1),
              q(us, 0.9), q(outside, 0.5), grasps);
  return 0;
}
