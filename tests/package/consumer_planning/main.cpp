// Plans a grasp of a box with the installed planning library alone.
#include <eigengrasp/core/data_paths.hpp>
#include <eigengrasp/core/primitives.hpp>
#include <eigengrasp/planning/grasp_planner.hpp>
#include <iostream>

int main() {
  const eigengrasp::HandModel hand = eigengrasp::HandModel::load(eigengrasp::resolveHandFile("human20"));
  auto box = std::make_shared<const eigengrasp::Mesh>(eigengrasp::makeBox(eigengrasp::Vec3(0.06, 0.06, 0.12)));
  eigengrasp::PlannerOptions o;
  o.threads = 1;
  const eigengrasp::PlanResult r = eigengrasp::GraspPlanner(hand, box, o).plan(
      {}, eigengrasp::TerminationCondition::stepLimit(100000) || eigengrasp::TerminationCondition::solutions(1));
  std::cout << "planning alone: " << eigengrasp::toString(r.status) << "\n";
  return r.grasps.empty() ? 1 : 0;
}
