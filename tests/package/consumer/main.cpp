// Loads a hand and closes it in free space, then runs the installed tabletop scene end to end, through
// the installed shared libraries; prints where the datasets were found.
#include <eigengrasp/core/data_paths.hpp>
#include <eigengrasp/core/primitives.hpp>
#include <eigengrasp/hand/auto_grasp.hpp>
#include <eigengrasp/pipelines/run.hpp>
#include <iostream>

int main() {
  const eigengrasp::HandModel hand = eigengrasp::HandModel::load(eigengrasp::resolveHandFile("human20"));
  eigengrasp::HandState state(hand);
  auto box = std::make_shared<const eigengrasp::Mesh>(eigengrasp::makeBox(eigengrasp::Vec3::Constant(0.05)));
  eigengrasp::HandScene hs = eigengrasp::HandScene::build(
      hand, box, eigengrasp::makeTransform(eigengrasp::Vec3(1, 1, 1), eigengrasp::Mat3::Identity()), false);
  const auto r = eigengrasp::autoGrasp(state, hs);
  std::cout << "datasets " << eigengrasp::datasetsDir().string() << "\n";
  std::cout << hand.name() << " " << hand.tree().numDofs() << " dofs, " << eigengrasp::toString(r.status) << "\n";
  eigengrasp::RunScene scene;
  const eigengrasp::RunResult run = eigengrasp::runScene(eigengrasp::datasetsDir() / "scenes/tabletop/run.yaml", scene);
  std::cout << "runScene: " << eigengrasp::toString(run.outcome) << ", target " << run.target << ", " << run.reach.timed.arm.points.size()
            << " trajectory points\n";
  return r.status == eigengrasp::AutoGraspStatus::Closed && run.ok() ? 0 : 1;
}
