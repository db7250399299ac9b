// Loads a hand and closes it in free space through the installed libraries.
#include <eigengrasp/core/primitives.hpp>
#include <eigengrasp/hand/auto_grasp.hpp>
#include <iostream>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const eigengrasp::HandModel hand = eigengrasp::HandModel::load(argv[1]);
  eigengrasp::HandState state(hand);
  auto box = std::make_shared<const eigengrasp::Mesh>(eigengrasp::makeBox(eigengrasp::Vec3::Constant(0.05)));
  eigengrasp::HandScene hs = eigengrasp::HandScene::build(
      hand, box, eigengrasp::makeTransform(eigengrasp::Vec3(1, 1, 1), eigengrasp::Mat3::Identity()), false);
  const auto r = eigengrasp::autoGrasp(state, hs);
  std::cout << hand.name() << " " << hand.tree().numDofs() << " dofs, " << eigengrasp::toString(r.status) << "\n";
  return r.status == eigengrasp::AutoGraspStatus::Closed ? 0 : 1;
}
