// The squeeze (planning/squeeze.hpp), checked from its definitions: the force plan's forces lie in their
// cones and balance, its margin is where the load share leaves a cone at the test's μ, the servo offsets
// are K⁻¹Jᵀf within the joint limits, and a grasp without contacts squeezes along the closing.
#include <gtest/gtest.h>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/hand/hand_scene.hpp"
#include "eigengrasp/hand/hand_state.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/planning/squeeze.hpp"
#include "hand_fixtures.hpp"

namespace eigengrasp {
namespace {

// The human hand's first grasps of the mug, and what the squeeze needs of them.
const PlanResult& planned() {
  static const PlanResult r = [] {
    PlannerOptions o;
    o.seed = 3;
    o.max_grasps = 4;
    o.closure_friction = 0.6;
    return GraspPlanner(test::human(), test::mug(), o)
        .plan({}, TerminationCondition::solutions(4) || TerminationCondition::stepLimit(test::kTestSteps));
  }();
  return r;
}

const std::vector<SqueezeInput>& grasps() {
  static const std::vector<SqueezeInput> out = [] {
    const PlanResult& r = planned();
    std::vector<SqueezeInput> v;
    for (const PlannedGrasp& g : r.grasps) {
      SqueezeInput in;
      in.T_object_palm = g.T_object_palm;
      in.grasp = g.posture;
      in.contacts = g.contacts;
      in.center = test::mug()->centerOfMass();
      in.radius = test::mug()->maxRadius();
      v.push_back(in);
    }
    return v;
  }();
  return out;
}

bool insideCone(const Vec3& f, const Vec3& n, double mu) {
  const double fn = -f.dot(n);
  return fn >= 0 && (f + fn * n).norm() <= mu * fn + 1e-9;
}

// The least-norm forces that cancel a unit push along axis d at the centre, over the contacts that press.
std::vector<Vec3> share(const SqueezeInput& g, const std::vector<Vec3>& forces, int d) {
  std::vector<int> use;
  double total = 0;
  for (std::size_t i = 0; i < forces.size(); ++i) total += std::max(0.0, -forces[i].dot(g.contacts[i].normal));
  for (std::size_t i = 0; i < forces.size(); ++i)
    if (-forces[i].dot(g.contacts[i].normal) > 1e-3 * total) use.push_back(static_cast<int>(i));
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(6, 3 * static_cast<Eigen::Index>(use.size()));
  for (std::size_t k = 0; k < use.size(); ++k) {
    const Vec3 r = (g.contacts[static_cast<std::size_t>(use[k])].point - g.center) / g.radius;
    for (int a = 0; a < 3; ++a) {
      const Vec3 e = Vec3::Unit(a);
      G.block<3, 1>(0, static_cast<Eigen::Index>(3 * k + a)) = e;
      G.block<3, 1>(3, static_cast<Eigen::Index>(3 * k + a)) = r.cross(e);
    }
  }
  Eigen::VectorXd w = Eigen::VectorXd::Zero(6);
  w[d / 2] = d % 2 == 0 ? 1.0 : -1.0;
  const Eigen::VectorXd x = -G.completeOrthogonalDecomposition().pseudoInverse() * w;
  std::vector<Vec3> out(forces.size(), Vec3::Zero());
  for (std::size_t k = 0; k < use.size(); ++k)
    out[static_cast<std::size_t>(use[k])] = x.segment<3>(static_cast<Eigen::Index>(3 * k));
  return out;
}

bool resists(const SqueezeInput& g, const std::vector<Vec3>& f, double push, double mu) {
  for (int d = 0; d < 6; ++d) {
    const std::vector<Vec3> s = share(g, f, d);
    for (std::size_t i = 0; i < f.size(); ++i)
      if (!insideCone(f[i] + push * s[i], g.contacts[i].normal, mu)) return false;
  }
  return true;
}

TEST(Squeeze, the_force_plan_presses_inside_its_cones_balances_and_resists_every_push_up_to_its_margin) {
  ASSERT_FALSE(grasps().empty());
  SqueezeOptions o;
  o.recipe = SqueezeRecipe::Forces;
  int planned = 0;
  for (const SqueezeInput& g : grasps()) {
    const SqueezePlan p = planSqueeze(test::human(), g, o);
    ASSERT_EQ(p.forces.size(), g.contacts.size());
    if (p.status != ForcePlanStatus::Planned) continue;
    ++planned;
    Vec3 net = Vec3::Zero(), moment = Vec3::Zero();
    double normal = 0;
    for (std::size_t i = 0; i < p.forces.size(); ++i) {
      EXPECT_TRUE(insideCone(p.forces[i], g.contacts[i].normal, o.plan_friction)) << i;
      net += p.forces[i];
      moment += (g.contacts[i].point - g.center).cross(p.forces[i]) / g.radius;
      normal += -p.forces[i].dot(g.contacts[i].normal);
    }
    EXPECT_NEAR(normal, p.grip, 1e-9 * p.grip);
    EXPECT_LT((net.norm() + moment.norm()) / p.grip,
              0.075);  // balanced: at most 5 % net wrench (6-norm) per newton of grip
    // Unclamped, it resists the protocol's push at the plan's μ, and its margin is where the test's μ stops holding.
    if (!p.clamped) {
      EXPECT_TRUE(resists(g, p.forces, o.push_force, o.plan_friction));
    }
    ASSERT_GT(p.margin, 0.0);
    EXPECT_TRUE(resists(g, p.forces, 0.99 * p.margin, o.test_friction));
    if (p.margin < 1e3) {
      EXPECT_FALSE(resists(g, p.forces, 1.02 * p.margin, o.test_friction));
    }
    EXPECT_NEAR(forcePlanMargin(g.contacts, p.forces, o.test_friction, g.center, g.radius), p.margin, 1e-9);
  }
  EXPECT_GT(planned, 0);
}

TEST(Squeeze, offsets_are_the_forces_through_the_jacobians_over_the_servo_stiffness_within_the_limits) {
  const HandModel& hand = test::human();
  const Eigen::VectorXd K = servoStiffness(hand, 5.0, 500.0);
  for (const SqueezeRecipe r : {SqueezeRecipe::Forces, SqueezeRecipe::Balanced}) {
    SqueezeOptions o;
    o.recipe = r;
    for (const SqueezeInput& g : grasps()) {
      const SqueezePlan p = planSqueeze(hand, g, o);
      EXPECT_EQ(p.recipe, r);
      EXPECT_LT((p.torques - K.cwiseProduct(p.posture - g.grasp)).cwiseAbs().maxCoeff(), 1e-12);
      for (int k = 0; k < hand.postureSize(); ++k) {
        const Joint& J = hand.tree().joints()[static_cast<std::size_t>(
            hand.tree().dofJoint(hand.postureDofs()[static_cast<std::size_t>(k)]))];
        EXPECT_GE(p.posture[k], J.lower - 1e-12);
        EXPECT_LE(p.posture[k], J.upper + 1e-12);
      }
      if (p.clamped) continue;
      // τ = Σ Jᵢᵀ fᵢ, each contact's point Jacobian at the grasp (root frame).
      const Eigen::VectorXd q = hand.treeConfiguration(g.grasp);
      KinematicData kd = hand.tree().makeData();
      hand.tree().forwardKinematics(q, kd);
      const Transform T_object_root = g.T_object_palm * hand.T_palm_root(q);
      Eigen::VectorXd tau = Eigen::VectorXd::Zero(hand.postureSize());
      for (std::size_t i = 0; i < g.contacts.size(); ++i) {
        const Transform T_object_link = T_object_root * kd.T_root_link[static_cast<std::size_t>(g.contacts[i].link)];
        const auto J = hand.tree().pointJacobian(q, kd, g.contacts[i].link,
                                                 T_object_link.inverse(Eigen::Isometry) * g.contacts[i].point);
        const Vec3 f_root = T_object_root.linear().transpose() * p.forces[i];
        for (int k = 0; k < hand.postureSize(); ++k)
          tau[k] += J.block<3, 1>(0, hand.postureDofs()[static_cast<std::size_t>(k)]).dot(f_root);
      }
      EXPECT_LT((tau - p.torques).cwiseAbs().maxCoeff(), 1e-9 + 1e-6 * tau.cwiseAbs().maxCoeff());
    }
  }
}

TEST(Squeeze, the_other_recipes_and_a_grasp_without_contacts) {
  const HandModel& hand = test::human();
  ASSERT_FALSE(grasps().empty());
  const SqueezeInput& g = grasps()[0];
  SqueezeOptions o;
  o.recipe = SqueezeRecipe::Bodex;
  const SqueezePlan b = planSqueeze(hand, g, o);
  // The pre-grasp is the grasp opened pre_open along the closing; bodex mirrors it through the grasp.
  EXPECT_LT((b.pre_grasp - openedPosture(hand, g.grasp, o.pre_open, o.prismatic_scale)).cwiseAbs().maxCoeff(), 1e-12);
  if (!b.clamped) {
    EXPECT_LT((b.posture - (2 * g.grasp - b.pre_grasp)).cwiseAbs().maxCoeff(), 1e-12);
  }
  o.recipe = SqueezeRecipe::Forces;
  SqueezeInput bare = g;
  bare.contacts.clear();
  const SqueezePlan c = planSqueeze(hand, bare, o);
  EXPECT_EQ(c.recipe, SqueezeRecipe::Closing);
  EXPECT_EQ(c.status, ForcePlanStatus::NoContacts);
  EXPECT_TRUE(c.forces.empty());
  o.recipe = SqueezeRecipe::Given;
  EXPECT_THROW(planSqueeze(hand, g, o), Error);
  EXPECT_EQ(parseSqueezeRecipe("forces"), SqueezeRecipe::Forces);
  EXPECT_FALSE(parseSqueezeRecipe("sideways").has_value());
  EXPECT_THROW(requireSqueezeRecipe("given", "--squeeze-recipe"), Error);
}

TEST(Squeeze, no_finger_is_squeezed_into_another) {
  const HandModel& hand = test::human();
  const HandScene hs = HandScene::build(hand, nullptr, Transform::Identity(), false);
  const SelfCollision sc = SelfCollision::build(hand, hs);
  HandState state(hand);
  int separated = 0;
  for (const SqueezeInput& g : grasps()) {
    // A squeeze that closes every finger to its limit drives them into each other.
    state.setConfiguration(hand.treeConfiguration(g.grasp) + 10.0 * hand.treeClosingDirection());
    SqueezePlan plan;
    plan.posture = hand.postureOf(state.configuration());
    plan.torques = Eigen::VectorXd::Constant(hand.postureSize(), 1.0);
    state.setConfiguration(hand.treeConfiguration(g.grasp));
    ASSERT_FALSE(sc.collides(state, hs)) << "the planner's grasps are free";
    state.setConfiguration(hand.treeConfiguration(plan.posture));
    if (!sc.collides(state, hs)) continue;
    const SqueezePlan before = plan;
    ASSERT_TRUE(separateSqueeze(plan, g.grasp, sc, hs, state));
    ++separated;
    state.setConfiguration(hand.treeConfiguration(plan.posture));
    EXPECT_FALSE(sc.collides(state, hs));
    EXPECT_TRUE(plan.clamped);
    for (int i = 0; i < hand.postureSize(); ++i) {  // each joint between the grasp and where it was sent
      const double lo = std::min(g.grasp[i], before.posture[i]), hi = std::max(g.grasp[i], before.posture[i]);
      EXPECT_GE(plan.posture[i], lo - 1e-9) << i;
      EXPECT_LE(plan.posture[i], hi + 1e-9) << i;
      const double was = before.posture[i] - g.grasp[i];
      if (std::abs(was) > 1e-9) {
        EXPECT_NEAR(plan.torques[i], (plan.posture[i] - g.grasp[i]) / was, 1e-9) << i;
      }
    }
    EXPECT_GT((plan.posture - before.posture).cwiseAbs().maxCoeff(), 0.0) << "something moved back";
  }
  EXPECT_GT(separated, 0) << "no test squeeze collided: the test shows nothing";
  // The planner's own squeezes are free of the hand itself.
  ASSERT_FALSE(planned().grasps.empty());
  for (const PlannedGrasp& g : planned().grasps) {
    state.setConfiguration(hand.treeConfiguration(g.squeeze.posture));
    EXPECT_FALSE(sc.collides(state, hs));
  }
}

}  // namespace
}  // namespace eigengrasp
