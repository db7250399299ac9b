#include <gtest/gtest.h>

#include <functional>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/robot_description.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

namespace {

// The descriptions of every shipped hand, URDF and MJCF alike.
std::vector<std::filesystem::path> shippedDescriptions() {
  const auto h = test::datasets() / "hands";
  return {h / "human20/human20.urdf", h / "monkey20/monkey20.urdf", h / "barrett/bh282.urdf",
          h / "panda_gripper/panda_gripper.urdf", h / "shadow/right_hand.xml"};
}

Eigen::VectorXd randomConfiguration(const KinematicTree& tree, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(tree.numDofs());
  for (int d = 0; d < tree.numDofs(); ++d) q[d] = tree.lowerLimits()[d] + u(rng) * (tree.upperLimits()[d] - tree.lowerLimits()[d]);
  return q;
}

Vec3 rotationDifference(const Mat3& R1, const Mat3& R0) {
  const Eigen::AngleAxisd aa(R1 * R0.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace

// Property suite, run on every hand: the analytic point Jacobian is the derivative of forward kinematics.
TEST(Kinematics, jacobian_matches_finite_differences_of_fk_for_every_hand) {
  std::mt19937 rng(21);
  for (const auto& path : shippedDescriptions()) {
    const KinematicTree tree = loadRobotDescription(path);
    KinematicData data = tree.makeData(), plus = tree.makeData(), minus = tree.makeData();
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = randomConfiguration(tree, rng);
      tree.forwardKinematics(q, data);
      for (int l = 0; l < static_cast<int>(tree.links().size()); ++l) {
        const Vec3 p_link(0.01 * (trial + 1), -0.02, 0.005);
        const auto J = tree.pointJacobian(q, data, l, p_link);
        for (int d = 0; d < tree.numDofs(); ++d) {
          const double h = 1e-6;
          Eigen::VectorXd qp = q, qm = q;
          qp[d] += h;
          qm[d] -= h;
          tree.forwardKinematics(qp, plus);
          tree.forwardKinematics(qm, minus);
          const Vec3 v = (plus.T_root_link[l] * p_link - minus.T_root_link[l] * p_link) / (2 * h);
          const Vec3 w = rotationDifference(plus.T_root_link[l].linear(), minus.T_root_link[l].linear()) / (2 * h);
          EXPECT_LT((J.block<3, 1>(0, d) - v).norm(), 1e-6) << path.filename() << " link " << tree.links()[l].name << " dof " << tree.dofName(d);
          EXPECT_LT((J.block<3, 1>(3, d) - w).norm(), 1e-6) << path.filename() << " link " << tree.links()[l].name << " dof " << tree.dofName(d);
        }
      }
      for (const auto& T : data.T_root_link) EXPECT_LT(orthonormalityError(T.linear()), 1e-12);
    }
  }
}

TEST(Kinematics, mimic_joints_follow_their_leader) {
  // Barrett: bh_j13 = (0.84/2.44)·bh_j12 and bh_j21 = bh_j11 (URDF <mimic>).
  const KinematicTree tree = loadUrdf(test::datasets() / "hands/barrett/bh282.urdf");
  const int j13 = tree.jointIndex("bh_j13_joint");
  ASSERT_GE(j13, 0);
  EXPECT_EQ(tree.drive(j13).dof, tree.dofIndex("bh_j12_joint"));
  EXPECT_NEAR(tree.drive(j13).multiplier, 0.84 / 2.44, 1e-12);
  EXPECT_EQ(tree.dofIndex("bh_j13_joint"), -1);
  EXPECT_EQ(tree.numDofs(), 4);
  KinematicData data = tree.makeData();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  q[tree.dofIndex("bh_j12_joint")] = 1.2;
  tree.forwardKinematics(q, data);
  const Joint& J = tree.joints()[j13];
  const Transform T_rel = data.T_root_link[J.parent_link].inverse() * data.T_root_link[J.child_link];
  const Transform expected = J.T_parent_joint * Transform(Eigen::AngleAxisd(1.2 * 0.84 / 2.44, J.axis));
  EXPECT_TRUE(T_rel.isApprox(expected, 1e-12));
}

TEST(Kinematics, tree_structure_errors_are_reported) {
  auto link = [](const char* n) { Link l; l.name = n; return l; };
  {
    KinematicTree t;
    t.addLink(link("a"));
    t.addLink(link("b"));
    EXPECT_THROW(t.finalize("two_roots"), Error);
  }
  {
    KinematicTree t;
    t.addLink(link("a"));
    t.addLink(link("a"));
    EXPECT_THROW(t.finalize("duplicate"), Error);
  }
  // Two links joined by one revolute joint, altered by `edit`.
  auto twoLinks = [&](const std::function<void(Joint&)>& edit) {
    KinematicTree t;
    Joint j;
    j.name = "j";
    j.type = JointType::Revolute;
    j.parent_link = t.addLink(link("a"));
    j.child_link = t.addLink(link("b"));
    edit(j);
    t.addJoint(j);
    return t;
  };
  EXPECT_NO_THROW(twoLinks([](Joint&) {}).finalize("fine"));
  EXPECT_THROW(twoLinks([](Joint& j) { j.lower = 1.0, j.upper = -1.0; }).finalize("bad_limits"), Error);
  EXPECT_THROW(twoLinks([](Joint& j) { j.mimic_joint = j.name; }).finalize("mimic_cycle"), Error);  // mimics itself
  EXPECT_THROW(twoLinks([](Joint& j) { j.axis = Vec3::Zero(); }).finalize("zero_axis"), Error);
}

TEST(Kinematics, wrong_configuration_size_is_rejected) {
  const KinematicTree tree = loadUrdf(test::datasets() / "hands/human20/human20.urdf");
  KinematicData data = tree.makeData();
  EXPECT_THROW(tree.forwardKinematics(Eigen::VectorXd::Zero(3), data), Error);
}
