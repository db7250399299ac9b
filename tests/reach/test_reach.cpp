#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <random>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/reach/reach_planner.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
std::shared_ptr<const ArmModel> panda(const std::string& hand = "") {
  static std::map<std::string, std::shared_ptr<const ArmModel>> cache;
  auto& a = cache[hand];
  if (!a) a = std::make_shared<const ArmModel>(ArmModel::load(resolveArmFile("panda"), hand));
  return a;
}

Eigen::VectorXd randomArm(const ArmModel& arm, std::mt19937& rng) {
  Eigen::VectorXd q(arm.armDofs());
  for (int i = 0; i < arm.armDofs(); ++i)
    q[i] = std::uniform_real_distribution<double>(arm.tree().lowerLimits()[i], arm.tree().upperLimits()[i])(rng);
  return q;
}

// A table whose top is 2 mm below the arm's base, a 5 × 5 × 10 cm box to grasp in front of the arm and
// two more objects beside it (the "Panda over a table with 3 objects").
// IK bounded by its restarts (and so the same on a slow machine), not by its 50 ms default clock.
IkOptions iterationBoundIk() {
  IkOptions o;
  o.max_restarts = 20;
  return o;
}

CollisionWorld tabletop(std::shared_ptr<const ArmModel> arm) {
  CollisionWorld w(std::move(arm));
  w.addBox("table", Vec3(1.6, 1.2, 0.04), makeTransform(Vec3(0.3, 0, -0.022), Mat3::Identity()));
  w.addBox("target", Vec3(0.05, 0.05, 0.10), makeTransform(Vec3(0.5, 0.0, 0.05), Mat3::Identity()));
  w.addMesh("can", std::make_shared<const Mesh>(makeCylinder(0.035, 0.12, 32)),
            makeTransform(Vec3(0.45, 0.22, 0.06), Mat3::Identity()));
  w.addBox("carton", Vec3(0.08, 0.16, 0.2), makeTransform(Vec3(0.55, -0.25, 0.1), Mat3::Identity()));
  return w;
}

// A top grasp of the panda gripper: palm z (its approach) pointing down, the approach point `depth`
// below the top of an object at `top`, fingers open 4 cm each, closed on a 5 cm box.
ReachGoal topGrasp(const ArmModel& arm, const Vec3& top, double yaw = 0.0, double depth = 0.03) {
  ReachGoal g;
  const Mat3 R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  const Vec3 approach_point = top - Vec3(0, 0, depth);
  g.T_base_palm = makeTransform(approach_point - R * arm.T_palm_approach().translation(), R);
  g.pre_grasp = Eigen::VectorXd::Constant(1, 0.04);
  g.grasp = Eigen::VectorXd::Constant(1, 0.025);
  return g;
}
}  // namespace

TEST(ArmModel, the_panda_loads_with_its_hand_limits_srdf_and_home) {
  const auto arm = panda();
  EXPECT_EQ(arm->armDofs(), 7);
  EXPECT_EQ(arm->tree().numDofs(), 7 + arm->hand().tree().numDofs());
  EXPECT_EQ(arm->hand().name(), "panda_gripper");
  EXPECT_EQ(arm->armJointNames().front(), "panda_joint1");
  EXPECT_NEAR(arm->velocityLimits()[0], 2.175, 1e-9);  // arm.yaml's (Franka's documented), not the URDF's 2.3925
  EXPECT_NEAR(arm->velocityLimits()[6], 2.61, 1e-9);
  EXPECT_NEAR(arm->velocityLimits()[7],
              arm->tree().joints()[static_cast<std::size_t>(arm->tree().dofJoint(7))].velocity,
              1e-12);  // the hand's: its URDF
  EXPECT_NEAR(arm->accelerationLimits()[1], 7.5, 1e-12);
  EXPECT_NEAR(arm->accelerationLimits()[7], 5.0 * arm->velocityLimits()[7], 1e-12);
  EXPECT_TRUE(
      arm->pairDisabled(arm->tree().linkIndex("panda_link0"), arm->tree().linkIndex("panda_link2")));  // SRDF "Never"
  EXPECT_FALSE(arm->pairDisabled(arm->tree().linkIndex("panda_link0"), arm->tree().linkIndex("panda_link5")));
  EXPECT_TRUE(arm->pairDisabled(arm->palmLink(), arm->tree().linkIndex("panda_link7")));
  // Home is the SRDF's "ready" state.
  EXPECT_NEAR(arm->home()[3], -2.356, 1e-9);
  ASSERT_GE(arm->namedStates().size(), 2u);
  // The mount: panda_hand at panda_link8 turned −45° about z, as in panda.urdf; the palm at home is above
  // the table, pointing down.
  KinematicData d = arm->tree().makeData();
  const Transform T = arm->T_base_palm(arm->home(), d);
  const Transform T_flange = d.T_root_link[static_cast<std::size_t>(arm->flangeLink())];
  EXPECT_LT((T_flange.inverse(Eigen::Isometry) * T).translation().norm(), 1e-9);
  EXPECT_GT(T.translation().z(), 0.3);
  EXPECT_LT((T.linear() * Vec3::UnitZ()).z(), -0.99);
}

TEST(ArmModel, any_hand_mounts_with_its_approach_along_the_flange_axis) {
  for (const char* hand : {"human20", "barrett", "shadow"}) {
    const auto arm = panda(hand);
    const Vec3 d = arm->T_flange_palm().linear() * arm->T_palm_approach().linear().col(2);
    EXPECT_NEAR(d.z(), 1.0, 1e-9) << hand;
    const Vec3 o = arm->T_flange_palm() * arm->T_palm_approach().translation();  // on the flange's axis
    EXPECT_LT(o.head<2>().norm(), 1e-9) << hand;
    EXPECT_GT(o.z(), 0.0) << hand;
    // At home the arm and its new hand are free of collision with themselves.
    CollisionWorld w(arm);
    KinematicData data = arm->tree().makeData();
    EXPECT_TRUE(w.isValid(arm->home(), data)) << hand << ": " << w.check(arm->home(), data).what;
  }
}

TEST(ArmModel, bad_files_are_errors_that_name_the_problem) {
  const fs::path dir = test::tempDir("arm_bad");
  const fs::path src = resolveArmFile("panda").parent_path();
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  for (const auto& e : fs::directory_iterator(src))
    if (e.is_regular_file()) fs::copy_file(e.path(), dir / e.path().filename(), fs::copy_options::overwrite_existing);
  fs::create_directories(dir / "meshes");
  fs::copy(src / "meshes", dir / "meshes", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  auto expectError = [&](const fs::path& yaml, const std::string& needle) {
    try {
      ArmModel::load(yaml);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const std::string arm_only =
      "name: p\ndescription: panda_arm.urdf\nsrdf: panda.srdf\nbase_link: panda_link0\nflange_link: panda_link8\n";
  const std::string good = arm_only + "hand: panda_gripper\n";
  expectError(dir / "nothing.yaml", "no such arm file");
  // Found by fuzz_yaml_arm: a scalar where the mounts map belongs let yaml-cpp's BadSubscript escape.
  expectError(write("mounts.yaml", good + "mounts: \"x\"\n"), "mounts: expected a map");
  expectError(write("typo.yaml", good + "mount: {}\n"), "mount: unknown key (did you mean 'mounts'?");
  expectError(write("a1.yaml", good + "home: [0, 0, 0]\n"), "home: 3 values");
  expectError(write("a2.yaml", good + "home: [0, 0, 0, 0.5, 0, 0, 0]\n"), "outside its limits");  // joint 4 ≤ 0.087
  expectError(write("a3.yaml", good + "home: sleeping\n"), "no SRDF state 'sleeping'");
  expectError(write("a4.yaml",
                    "description: panda_arm.urdf\nbase_link: panda_link0\nflange_link: nowhere\nhand: panda_gripper\n"),
              "flange_link: no link 'nowhere'");
  write("broken.srdf", "<robot><disable_collisions link1=\"a\"");
  expectError(write("a5.yaml",
                    "description: panda_arm.urdf\nsrdf: broken.srdf\nbase_link: panda_link0\nflange_link: "
                    "panda_link8\nhand: panda_gripper\n"),
              "malformed SRDF");
  write("broken.urdf",
        "<robot name=\"x\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child "
        "link=\"zz\"/></joint></robot>");
  try {
    ArmModel::load(write("a6.yaml", "description: broken.urdf\nbase_link: a\nflange_link: a\nhand: panda_gripper\n"));
    ADD_FAILURE() << "a broken URDF loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.urdf"), std::string::npos) << e.what();
  }
  expectError(write("a7.yaml", arm_only + "hand: no_such_hand\n"), "no such hand");
}

TEST(Ik, forward_kinematics_round_trips_are_solved_within_1_mm_and_half_a_degree) {
  const auto arm = panda();
  std::mt19937 rng(3);
  KinematicData d = arm->tree().makeData();
  int solved = 0;
  const int trials = 500;
  for (int t = 0; t < trials; ++t) {
    const Eigen::VectorXd q = arm->configuration(randomArm(*arm, rng), Eigen::VectorXd::Constant(1, 0.04));
    const Transform target = arm->T_base_palm(q, d);
    IkOptions o;
    const IkResult r = solveIk(*arm, target, arm->home(), o);
    if (!r.ok()) continue;
    const auto [pe, ae] = palmError(*arm, r.solutions.front(), target);
    EXPECT_LT(pe, 1e-3);
    EXPECT_LT(ae, 0.5 * M_PI / 180);
    for (int i = 0; i < arm->armDofs(); ++i) {
      EXPECT_GE(r.solutions.front()[i], arm->tree().lowerLimits()[i]);
      EXPECT_LE(r.solutions.front()[i], arm->tree().upperLimits()[i]);
    }
    solved += pe < 1e-3 && ae < 0.5 * M_PI / 180;
  }
  EXPECT_GE(solved, 0.99 * trials) << solved << " of " << trials;
}

TEST(Ik, several_distinct_solutions_and_an_unreachable_pose_within_the_budget) {
  const auto arm = panda();
  KinematicData d = arm->tree().makeData();
  std::mt19937 rng(4);
  const Transform target =
      arm->T_base_palm(arm->configuration(randomArm(*arm, rng), Eigen::VectorXd::Constant(1, 0.02)), d);
  IkOptions o;
  o.solutions = 3;
  const IkResult r = solveIk(*arm, target, arm->home(), o);
  ASSERT_TRUE(r.ok()) << r.reason;
  ASSERT_GE(r.solutions.size(), 2u);
  for (std::size_t a = 0; a < r.solutions.size(); ++a)
    for (std::size_t b = a + 1; b < r.solutions.size(); ++b)
      EXPECT_GE((r.solutions[a] - r.solutions[b]).head(7).cwiseAbs().maxCoeff(), o.distinct);
  EXPECT_NEAR(r.solutions[0][7], arm->home()[7], 1e-12);  // the hand keeps the seed's posture
  // 2 m away: not solved, after every restart the options allow (an iteration bound, not a clock).
  const IkResult far =
      solveIk(*arm, makeTransform(Vec3(2.0, 0, 0.5), Mat3::Identity()), arm->home(), iterationBoundIk());
  EXPECT_FALSE(far.ok());
  EXPECT_EQ(far.status, IkResult::Status::NotSolved);
  EXPECT_NE(far.reason.find("best position error"), std::string::npos);
  Eigen::VectorXd bad = arm->home();
  bad[2] = std::nan("");
  EXPECT_THROW(solveIk(*arm, target, bad), Error);
  EXPECT_THROW(solveIk(*arm, target, Eigen::VectorXd::Zero(3)), Error);
}

TEST(CollisionWorld, objects_and_self_collisions_are_found_and_agree_with_the_full_list) {
  const auto arm = panda();
  CollisionWorld w = tabletop(arm);
  KinematicData d = arm->tree().makeData();
  EXPECT_TRUE(w.isValid(arm->home(), d)) << w.check(arm->home(), d).what;
  // A box around the elbow.
  CollisionWorld boxed(arm);
  const Vec3 elbow = (arm->tree().forwardKinematics(arm->home(), d),
                      d.T_root_link[static_cast<std::size_t>(arm->tree().linkIndex("panda_link4"))].translation());
  boxed.addBox("block", Vec3(0.1, 0.1, 0.1), makeTransform(elbow, Mat3::Identity()));
  const auto c = boxed.check(arm->home(), d);
  EXPECT_FALSE(c.valid);
  EXPECT_NE(c.what.find("block"), std::string::npos) << c.what;
  EXPECT_THROW(boxed.addBox("block", Vec3(0.1, 0.1, 0.1), Transform::Identity()), Error);
  EXPECT_THROW(boxed.addBox("flat", Vec3(0.1, 0.0, 0.1), Transform::Identity()), Error);
  // Random configurations: the first-hit check agrees with the full list; some are in self-collision.
  std::mt19937 rng(5);
  int self = 0;
  for (int t = 0; t < 300; ++t) {
    const Eigen::VectorXd q = arm->configuration(randomArm(*arm, rng), Eigen::VectorXd::Constant(1, 0.04));
    const auto all = w.collisions(q);
    EXPECT_EQ(w.isValid(q, d), all.empty());
    self += std::any_of(all.begin(), all.end(), [&](const std::string& s) {
      return s.find("table") == std::string::npos && s.find("target") == std::string::npos &&
             s.find("can") == std::string::npos && s.find("carton") == std::string::npos;
    });
  }
  EXPECT_GT(self, 0);  // self-collision is checked
  // The target may touch the hand only when allowed.
  const int target = w.objectIndex("target");
  ReachGoal g = topGrasp(*arm, Vec3(0.5, 0, 0.10), 0.0, 0.03);
  const IkResult ik = solveIk(*arm, g.T_base_palm, arm->configuration(arm->armPart(arm->home()), g.grasp));
  ASSERT_TRUE(ik.ok());
  Eigen::VectorXd closed = ik.solutions.front();
  closed[7] = 0.02;  // fingers 4 cm apart on a 5 cm box: they press into it
  EXPECT_FALSE(w.isValid(closed, d));
  EXPECT_TRUE(w.isValid(closed, d, target)) << w.check(closed, d, target).what;
}

TEST(Reach, a_top_grasp_among_three_objects_is_reached_by_a_checked_timed_trajectory) {
  const auto arm = panda();
  const CollisionWorld w = tabletop(arm);
  const int target = w.objectIndex("target");
  const ReachGoal g = topGrasp(*arm, Vec3(0.5, 0, 0.10));
  const ReachResult r = planReach(w, arm->home(), g, target);
  ASSERT_TRUE(r.ok()) << toString(r.status) << ": " << r.reason;
  ASSERT_GE(r.trajectory.size(), 3u);
  EXPECT_EQ(r.trajectory.front().q, arm->home());
  const auto [pe, ae] = palmError(*arm, r.trajectory.back().q, g.T_base_palm);
  EXPECT_LT(pe, 1e-3);
  EXPECT_LT(ae, 0.01);
  EXPECT_NEAR(r.trajectory.back().q[7], 0.025, 1e-9);  // closed
  // Every segment, sampled finer than the planner's resolution, is free of collision (the target may
  // touch the hand at the end of the approach and while closing); time grows and no joint is too fast.
  KinematicData d = arm->tree().makeData();
  const Eigen::VectorXd vmax = arm->velocityLimits() * ReachOptions{}.timing.velocity_scale;
  for (std::size_t k = 1; k < r.trajectory.size(); ++k) {
    const auto &a = r.trajectory[k - 1], &b = r.trajectory[k];
    EXPECT_GT(b.t, a.t);
    EXPECT_LE(((b.q - a.q).cwiseAbs().array() / vmax.array()).maxCoeff(), b.t - a.t + 1e-9);
    const int steps = static_cast<int>(std::ceil((b.q - a.q).norm() / 0.01)) + 1;
    for (int s = 0; s <= steps; ++s) {
      const Eigen::VectorXd q = a.q + (b.q - a.q) * (static_cast<double>(s) / steps);
      const int allowed =
          (b.segment == PathSegment::Close || b.segment == PathSegment::Approach || b.segment == PathSegment::Squeeze)
              ? target
              : -1;
      EXPECT_TRUE(w.isValid(q, d, allowed))
          << "segment " << k << " (" << toString(b.segment) << "): " << w.check(q, d, allowed).what;
    }
  }
  // The approach is straight: the palm moves along its approach direction.
  const Vec3 dir = g.T_base_palm.linear() * arm->T_palm_approach().linear().col(2);
  for (const auto& wp : r.trajectory)
    if (wp.segment == PathSegment::Approach) {
      const Vec3 off = arm->T_base_palm(wp.q, d).translation() - g.T_base_palm.translation();
      EXPECT_LT((off - off.dot(dir) * dir).norm(), 1e-3);
    }
}

TEST(Reach, unreachable_colliding_and_blocked_goals_get_their_status) {
  const auto arm = panda();
  const CollisionWorld w = tabletop(arm);
  const int target = w.objectIndex("target");
  ReachOptions o;
  o.ik = iterationBoundIk();
  // Out of reach.
  EXPECT_EQ(planReach(w, arm->home(), topGrasp(*arm, Vec3(1.5, 0, 0.1)), target, o).status, ReachResult::Status::NoIk);
  // Inside the table: the approach (or the pre-grasp) collides.
  const ReachResult sunk = planReach(w, arm->home(), topGrasp(*arm, Vec3(0.3, 0.4, -0.05)), target, o);
  EXPECT_TRUE(sunk.status == ReachResult::Status::ApproachBlocked ||
              sunk.status == ReachResult::Status::PreGraspInCollision)
      << toString(sunk.status) << ": " << sunk.reason;
  // Through the carton.
  const ReachResult through = planReach(w, arm->home(), topGrasp(*arm, Vec3(0.55, -0.25, 0.12), 0.0, 0.05), -1, o);
  EXPECT_FALSE(through.ok());
  EXPECT_NE(through.reason.find("carton"), std::string::npos) << through.reason;
  // A start in collision.
  CollisionWorld blocked = tabletop(arm);
  KinematicData d = arm->tree().makeData();
  arm->tree().forwardKinematics(arm->home(), d);
  blocked.addBox("wall", Vec3(0.05, 0.05, 0.05),
                 d.T_root_link[static_cast<std::size_t>(arm->tree().linkIndex("panda_link4"))]);
  const ReachResult stuck =
      planReach(blocked, arm->home(), topGrasp(*arm, Vec3(0.5, 0, 0.10)), blocked.objectIndex("target"), o);
  EXPECT_EQ(stuck.status, ReachResult::Status::StartInCollision);
  EXPECT_NE(stuck.reason.find("wall"), std::string::npos);
  // Bad input.
  ReachOptions unknown;
  unknown.planner = "Teleport";
  EXPECT_THROW(planReach(w, arm->home(), topGrasp(*arm, Vec3(0.5, 0, 0.1)), target, unknown), Error);
  ReachGoal nan_goal = topGrasp(*arm, Vec3(0.5, 0, 0.1));
  nan_goal.T_base_palm.translation().x() = std::nan("");
  EXPECT_THROW(planReach(w, arm->home(), nan_goal, target), Error);
  EXPECT_THROW(planReach(w, arm->home(), topGrasp(*arm, Vec3(0.5, 0, 0.1)), 17), Error);
}

TEST(Reach, the_approach_test_agrees_with_the_full_plan_without_planning_a_path) {
  // planApproach is planReach's first part: the same pre-grasp and grasp where the reach succeeds, the
  // same status where it fails before OMPL, and only approach and close waypoints.
  const auto arm = panda();
  const CollisionWorld w = tabletop(arm);
  const int target = w.objectIndex("target");
  ReachOptions o;
  o.ik = iterationBoundIk();
  const ReachGoal g = topGrasp(*arm, Vec3(0.5, 0, 0.10));
  const ReachResult a = planApproach(w, arm->home(), g, target, o);
  const ReachResult full = planReach(w, arm->home(), g, target, o);
  ASSERT_TRUE(a.ok()) << a.reason;
  ASSERT_TRUE(full.ok()) << full.reason;
  EXPECT_EQ(a.q_pre_grasp, full.q_pre_grasp);
  EXPECT_EQ(a.q_grasp, full.q_grasp);
  EXPECT_EQ(a.plan_seconds, 0.0);
  ASSERT_FALSE(a.trajectory.empty());
  EXPECT_EQ(a.trajectory.front().q, a.q_pre_grasp);
  EXPECT_EQ(a.trajectory.back().q, a.q_grasp);
  for (const auto& wp : a.trajectory)
    EXPECT_TRUE(wp.segment == PathSegment::Approach || wp.segment == PathSegment::Close) << toString(wp.segment);
  for (const Vec3& p : {Vec3(1.5, 0, 0.1), Vec3(0.3, 0.4, -0.05)}) {
    const ReachResult fa = planApproach(w, arm->home(), topGrasp(*arm, p), target, o);
    const ReachResult ff = planReach(w, arm->home(), topGrasp(*arm, p), target, o);
    EXPECT_FALSE(fa.ok());
    EXPECT_EQ(fa.status, ff.status) << fa.reason << " / " << ff.reason;  // typed outcomes, not texts
  }
}

TEST(Reach, a_goal_with_a_squeeze_ends_in_a_squeeze_segment_that_presses_on_past_the_grasp) {
  const auto arm = panda();
  const CollisionWorld w = tabletop(arm);
  const int target = w.objectIndex("target");
  ReachOptions o;
  o.ik = iterationBoundIk();
  ReachGoal g = topGrasp(*arm, Vec3(0.5, 0, 0.10));
  g.squeeze = Eigen::VectorXd::Constant(1, 0.02);  // 5 mm further in than touching the 5 cm box
  const ReachResult r = planReach(w, arm->home(), g, target, o);
  ASSERT_TRUE(r.ok()) << r.reason;
  ASSERT_EQ(r.q_squeeze.size(), r.q_grasp.size());
  EXPECT_NEAR(r.q_grasp[7], 0.025, 1e-12);
  EXPECT_NEAR(r.q_squeeze[7], 0.02, 1e-12);
  EXPECT_EQ(r.trajectory.back().q, r.q_squeeze);
  EXPECT_EQ(r.trajectory.back().segment, PathSegment::Squeeze);
  // The segments come in order, and the squeeze follows the closing.
  int last = -1, squeezes = 0;
  for (const auto& wp : r.trajectory) {
    EXPECT_GE(static_cast<int>(wp.segment), last) << toString(wp.segment);
    last = static_cast<int>(wp.segment);
    squeezes += wp.segment == PathSegment::Squeeze;
  }
  EXPECT_EQ(squeezes, std::max(1, o.close_steps / 2));
  ASSERT_FALSE(r.timed.segments.empty());
  EXPECT_EQ(r.timed.segments.back(), PathSegment::Squeeze);
  // A squeeze that does not fit the hand is refused.
  g.squeeze = Eigen::VectorXd::Constant(2, 0.02);
  EXPECT_THROW(planApproach(w, arm->home(), g, target, o), Error);
}

TEST(ArmModel, the_reach_bound_holds_over_random_configurations) {
  const auto arm = panda("human20");
  EXPECT_GT(arm->reach(), 0.8);  // the Panda reaches 0.855 m to its flange
  EXPECT_LT(arm->reach(), 2.0);
  std::mt19937 rng(4);
  KinematicData d = arm->tree().makeData();
  double farthest = 0.0;
  for (int i = 0; i < 2000; ++i)
    farthest = std::max(
        farthest,
        arm->T_base_palm(arm->configuration(randomArm(*arm, rng), arm->hand().openPosture()), d).translation().norm());
  EXPECT_LE(farthest, arm->reach());
  EXPECT_GT(farthest, 0.5 * arm->reach());  // a bound, not a wild one
}

// (How closely OMPL keeps plan_time is not asserted here, since no test depends on the clock;
// bench/reach_stats measures the plan times.)
TEST(Reach, every_named_planner_plans) {
  const auto arm = panda();
  const CollisionWorld w = tabletop(arm);
  const ReachGoal g = topGrasp(*arm, Vec3(0.5, 0, 0.10));
  for (const std::string& p : plannerNames()) {
    ReachOptions o;
    o.planner = p;
    o.plan_time = 0.5;
    const ReachResult r = planReach(w, arm->home(), g, w.objectIndex("target"), o);
    EXPECT_TRUE(r.ok() || r.status == ReachResult::Status::Timeout) << p << ": " << r.reason;
  }
}

TEST(Reach, ranking_keeps_the_first_reachable_grasps_and_says_why_others_fail) {
  const auto arm = panda();
  const CollisionWorld w = tabletop(arm);
  ReachOptions o;
  o.ik = iterationBoundIk();
  const std::vector<ReachGoal> goals = {topGrasp(*arm, Vec3(1.5, 0, 0.1)), topGrasp(*arm, Vec3(0.5, 0, 0.10)),
                                        topGrasp(*arm, Vec3(0.5, 0, 0.10), M_PI / 2)};
  const Ranking one = rankByReachability(w, arm->home(), goals, w.objectIndex("target"), 1, o);
  ASSERT_EQ(one.reachable.size(), 1u);
  EXPECT_EQ(one.reachable[0].index, 1);
  ASSERT_EQ(one.failed.size(), 1u);
  EXPECT_EQ(one.failed[0].index, 0);
  EXPECT_EQ(one.failed[0].result.status, ReachResult::Status::NoIk);
  const Ranking two = rankByReachability(w, arm->home(), goals, w.objectIndex("target"), 2, o);
  EXPECT_EQ(two.reachable.size(), 2u);
  EXPECT_THROW(rankByReachability(w, arm->home(), goals, 0, 0, o), Error);
}

// The two reaches pass through the same waypoints.
void expectSameWaypoints(const ReachResult& a, const ReachResult& b) {
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t k = 0; k < a.trajectory.size(); ++k) EXPECT_EQ(a.trajectory[k].q, b.trajectory[k].q) << k;
}

// The tabletop world with the Panda and its gripper, the target's index, and IK bounded by restarts.
struct TabletopReach {
  std::shared_ptr<const ArmModel> arm = panda();
  CollisionWorld w = tabletop(arm);
  int target = w.objectIndex("target");
  ReachOptions o = [] {
    ReachOptions r;
    r.ik = iterationBoundIk();
    return r;
  }();
  ReachGoal top = topGrasp(*arm, Vec3(0.5, 0, 0.10));
};

TEST(Reach, a_known_approach_is_passed_on_not_recomputed_and_gives_the_same_reach) {
  const TabletopReach t;
  const auto& [arm, w, target, o, top] = t;
  ReachGoal g = top;
  const ReachResult fresh = planReach(w, arm->home(), g, target, o);
  ASSERT_TRUE(fresh.ok()) << fresh.reason;
  // A goal carrying its approach: the reach goes on from it (no IK at all), to the same trajectory.
  auto approach = std::make_shared<ReachResult>(planApproach(w, arm->home(), g, target, o));
  ASSERT_TRUE(approach->ok());
  approach->ik_seconds = 1234.0;  // a marker: kept, so no IK ran again
  g.approach = approach;
  const ReachResult reused = planReach(w, arm->home(), g, target, o);
  ASSERT_TRUE(reused.ok()) << reused.reason;
  EXPECT_EQ(reused.ik_seconds, 1234.0);
  EXPECT_EQ(reused.q_pre_grasp, fresh.q_pre_grasp);
  expectSameWaypoints(reused, fresh);
}

TEST(Reach, each_call_seeds_its_own_generators_so_a_seed_gives_the_same_path_whatever_ran_before) {
  // OMPL seeds every generator from one process-wide sequence; planReach seeds its sampler, RRTConnect
  // and the simplifier per call, so a trial's reach does not depend on what other trials planned.
  const TabletopReach t;
  const auto& [arm, w, target, base, g] = t;
  ReachOptions o = base;
  o.seed = 7;
  const ReachResult first = planReach(w, arm->home(), g, target, o);
  ReachOptions other = o;
  other.seed = 8;
  for (int k = 0; k < 3; ++k) planReach(w, arm->home(), g, target, other);  // other calls in between
  const ReachResult again = planReach(w, arm->home(), g, target, o);
  ASSERT_TRUE(first.ok() && again.ok()) << first.reason << " / " << again.reason;
  expectSameWaypoints(first, again);
}

TEST(Reach, termination_conditions_stop_ik_the_reach_and_the_ranking_with_their_reason) {
  const TabletopReach t;
  const auto& [arm, w, target, o, g] = t;
  // IK: a step limit of 3 iterations stops a far pose's search (the steps are iterations).
  const IkResult ik = solveIk(*arm, topGrasp(*arm, Vec3(1.5, 0, 0.1)).T_base_palm, arm->home(), o.ik,
                              TerminationCondition::stepLimit(3));
  EXPECT_EQ(ik.status, IkResult::Status::Stopped) << ik.reason;
  EXPECT_LE(ik.iterations, 4);
  // A cancelled reach is Stopped, not a failure of the goal.
  auto flag = std::make_shared<std::atomic<bool>>(true);
  const ReachResult r = planReach(w, arm->home(), g, target, o, TerminationCondition::cancelled(flag));
  EXPECT_EQ(r.status, ReachResult::Status::Stopped) << r.reason;
  // The ranking asks before each goal: after one goal tried, the rest are untried.
  const std::vector<ReachGoal> goals = {topGrasp(*arm, Vec3(1.5, 0, 0.1)), g, g};
  const Ranking k = rankByReachability(w, arm->home(), goals, target, 1, o, TerminationCondition::stepLimit(1));
  EXPECT_EQ(k.failed.size(), 1u);
  EXPECT_TRUE(k.reachable.empty());
  EXPECT_EQ(k.untried, 2);
  EXPECT_EQ(k.stopped, StopReason::Steps);
}

TEST(Trajectory, the_timed_reach_keeps_the_limits_passes_every_waypoint_and_is_continuous) {
  const TabletopReach setup;
  const auto& [arm, w, target, o, top] = setup;
  const ReachResult r = planReach(w, arm->home(), top, target, o);
  ASSERT_TRUE(r.ok()) << r.reason;
  const TimedTrajectory& t = r.timed;
  // Two groups, the arm's 7 joints and the hand's, on one clock.
  ASSERT_EQ(t.arm.joint_names.size(), 7u);
  EXPECT_EQ(t.arm.joint_names[0], "panda_joint1");
  ASSERT_EQ(t.hand.joint_names.size(), static_cast<std::size_t>(arm->tree().numDofs() - 7));
  ASSERT_EQ(t.arm.points.size(), t.hand.points.size());
  ASSERT_GE(t.arm.points.size(), r.trajectory.size() - 1);
  // The Panda's documented limits (arm.yaml) × the scales hold everywhere on the spline, and are used:
  // the trajectory is no slower than 3× what the tighter limit needs.
  const auto [rv, ra] = limitRatios(*arm, t, o.timing);
  EXPECT_LE(rv, 1.0 + 1e-6);
  EXPECT_LE(ra, 1.0 + 1e-6);
  EXPECT_GT(std::max(rv, ra), 0.33) << "the limits are far from used";
  EXPECT_DOUBLE_EQ(arm->velocityLimits()[0], 2.175);
  EXPECT_DOUBLE_EQ(arm->accelerationLimits()[1], 7.5);
  // Times increase; it starts and ends at rest; every waypoint is passed at its time.
  for (std::size_t k = 1; k < t.arm.points.size(); ++k)
    EXPECT_GT(t.arm.points[k].time_from_start, t.arm.points[k - 1].time_from_start);
  EXPECT_EQ(t.arm.points.front().velocities.norm(), 0.0);
  EXPECT_EQ(t.hand.points.back().velocities.norm(), 0.0);
  EXPECT_NEAR(t.duration, t.arm.points.back().time_from_start, 1e-12);
  for (std::size_t k = 0; k < r.trajectory.size(); ++k) {
    const auto& wp = r.trajectory[k];
    const auto it = std::find_if(t.arm.points.begin(), t.arm.points.end(),
                                 [&](const TrajectoryPoint& p) { return std::abs(p.time_from_start - wp.t) < 1e-12; });
    ASSERT_NE(it, t.arm.points.end()) << "waypoint " << k << " has no knot";
    EXPECT_LT((it->positions - wp.q.head(7)).cwiseAbs().maxCoeff(), 1e-9) << k;
  }
  // Continuity: each interval's motion is the cubic through its knots' positions and velocities, so
  // positions and velocities are continuous by construction; the acceleration is too (the spline is C²,
  // and at rest points between segments and at both ends it is zero): at every knot, the left cubic's
  // end acceleration equals the right cubic's start acceleration and the knot's written one.
  auto hermiteAcc = [](const TrajectoryPoint& a, const TrajectoryPoint& b, double u) {
    const double h = b.time_from_start - a.time_from_start;
    return Eigen::VectorXd(a.positions * ((12 * u - 6) / (h * h)) + a.velocities * ((6 * u - 4) / h) +
                           b.positions * ((-12 * u + 6) / (h * h)) + b.velocities * ((6 * u - 2) / h));
  };
  int moving = 0, resting = 0;
  for (std::size_t k = 1; k + 1 < t.arm.points.size(); ++k) {
    const auto &prev = t.arm.points[k - 1], &p = t.arm.points[k], &next = t.arm.points[k + 1];
    (p.velocities.norm() < 1e-9 ? resting : moving) += 1;
    const Eigen::VectorXd left = hermiteAcc(prev, p, 1.0), right = hermiteAcc(p, next, 0.0);
    const double scale = 1.0 + left.cwiseAbs().maxCoeff();
    EXPECT_LT((left - right).cwiseAbs().maxCoeff(), 1e-6 * scale) << "knot " << k;
    EXPECT_LT((left - p.accelerations).cwiseAbs().maxCoeff(), 1e-6 * scale) << "knot " << k;
  }
  EXPECT_GT(moving, 5);
  EXPECT_GE(resting, 2) << "the segments meet at rest";
  const std::size_t last = t.arm.points.size() - 1;
  EXPECT_LT(hermiteAcc(t.arm.points[0], t.arm.points[1], 0.0).cwiseAbs().maxCoeff(), 1e-6)
      << "it starts with zero acceleration";
  EXPECT_LT(hermiteAcc(t.arm.points[last - 1], t.arm.points[last], 1.0).cwiseAbs().maxCoeff(), 1e-6) << "and ends so";
  EXPECT_LE(t.max_deviation, o.timing.max_deviation + 1e-12);
  // Bad input is refused.
  EXPECT_THROW(timeParameterize(*arm, {}, o.timing), Error);
  TimingOptions bad;
  bad.acceleration_scale = 0.0;
  EXPECT_THROW(timeParameterize(*arm, r.trajectory, bad), Error);
}

TEST(Trajectory, a_cubic_through_collinear_knots_stays_on_the_line_and_a_corner_gets_knots) {
  const auto arm = panda();
  const Eigen::VectorXd a = arm->home();
  Eigen::VectorXd b = a, c = a;
  b[0] += 1.0;
  c[0] += 1.0, c[1] += 0.8;  // a right-angle corner at b
  std::vector<Waypoint> path{{0, a, PathSegment::Reach}, {0, b, PathSegment::Reach}, {0, c, PathSegment::Reach}};
  TimingOptions o;
  o.max_deviation = 0.005;
  const TimedTrajectory t = timeParameterize(*arm, path, o);
  EXPECT_LE(t.max_deviation, 0.005 + 1e-12);
  EXPECT_GT(t.arm.points.size(), 3u) << "the corner needs extra knots to stay within 5 mrad of the segments";
  ASSERT_EQ(t.waypoint_times.size(), 3u);
  EXPECT_EQ(t.waypoint_times[0], 0.0);
  EXPECT_GT(t.waypoint_times[1], 0.0);
  EXPECT_NEAR(t.waypoint_times[2], t.duration, 1e-12);
  const auto [rv, ra] = limitRatios(*arm, t, o);
  EXPECT_LE(rv, 1.0 + 1e-6);
  EXPECT_LE(ra, 1.0 + 1e-6);
  // A straight run (a to b alone) stays on its line: the free knots that zero the end accelerations lie on it.
  const TimedTrajectory straight = timeParameterize(*arm, {{0, a, PathSegment::Reach}, {0, b, PathSegment::Reach}}, o);
  EXPECT_LT(straight.max_deviation, 1e-9);
  EXPECT_EQ(straight.arm.points.size(), 4u);  // the two free knots at a third and two thirds
  // Velocities are continuous: between knots the cubic is C², and at a knot the left and right
  // intervals share its velocity; here the corner knot b is passed moving (not at rest).
  bool moving_at_b = false;
  for (std::size_t k = 0; k < t.arm.points.size(); ++k)
    if (std::abs(t.arm.points[k].time_from_start - t.waypoint_times[1]) < 1e-12)
      moving_at_b = t.arm.points[k].velocities.norm() > 1e-6;
  EXPECT_TRUE(moving_at_b);
}
