#include <gtest/gtest.h>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/robot_description.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <utility>
#include "test_support.hpp"

using namespace eigengrasp;

namespace {
ErrorCode codeOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.code();
  }
  return ErrorCode::Internal;  // nothing thrown: the tests below treat that as failure
}
}  // namespace

TEST(Urdf, panda_arm_loads_with_its_joint_limits_in_file_order) {
  EIGENGRASP_REQUIRE_SHARED("moveit_resources/panda_description/urdf/panda.urdf");
  const KinematicTree tree = loadUrdf(test::sharedData() / "moveit_resources/panda_description/urdf/panda.urdf");
  ASSERT_GE(tree.numDofs(), 7);
  EXPECT_EQ(tree.dofName(0), "panda_joint1");
  EXPECT_EQ(tree.dofName(6), "panda_joint7");
  const int j4 = tree.dofIndex("panda_joint4");
  EXPECT_NEAR(tree.lowerLimits()[j4], -3.1416, 1e-9);  // <limit>, not the softer safety limits
  EXPECT_NEAR(tree.upperLimits()[j4], 0.0873, 1e-9);
  EXPECT_FALSE(tree.links()[tree.linkIndex("panda_link1")].collisions.empty());  // package:// mesh resolved
}

TEST(Urdf, human20_has_the_graspit_chain) {
  const KinematicTree tree = loadUrdf(test::datasets() / "hands/human20/human20.urdf");
  EXPECT_EQ(tree.numDofs(), 20);
  // GraspIt! HumanHand20DOF: index flexion −10..90°, thumb d17 −50..25°.
  EXPECT_NEAR(tree.upperLimits()[tree.dofIndex("index_mcp")], 90.0 * M_PI / 180.0, 1e-8);
  EXPECT_NEAR(tree.lowerLimits()[tree.dofIndex("thumb_abd")], -50.0 * M_PI / 180.0, 1e-8);
}

TEST(Urdf, errors_name_the_problem) {
  const auto dir = test::tempDir("urdf");
  test::writeFile(dir / "broken.urdf", "<robot name='x'><link name='a'></robot>");
  test::writeFile(dir / "mimic.urdf",
                  "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
                  "<child link='b'/><axis xyz='0 0 1'/><limit lower='0' upper='1' effort='1' velocity='1'/>"
                  "<mimic joint='nosuch'/></joint></robot>");
  test::writeFile(dir / "mesh.urdf",
                  "<robot name='x'><link name='a'><collision><geometry><mesh filename='package://p/none.stl'/></geometry>"
                  "</collision></link></robot>");
  test::writeFile(dir / "garbage.stl", "solid x\n facet normal 0 0 banana\n");
  test::writeFile(dir / "bad_mesh.urdf",
                  "<robot name='x'><link name='a'><collision><geometry><mesh filename='garbage.stl'/></geometry>"
                  "</collision></link></robot>");
  EXPECT_EQ(codeOf([&] { loadUrdf(dir / "bad_mesh.urdf"); }), ErrorCode::ParseError);
  EXPECT_EQ(codeOf([&] { loadUrdf(dir / "missing.urdf"); }), ErrorCode::FileNotFound);
  EXPECT_EQ(codeOf([&] { loadUrdf(dir / "broken.urdf"); }), ErrorCode::ParseError);
  EXPECT_EQ(codeOf([&] { loadUrdf(dir / "mimic.urdf"); }), ErrorCode::ParseError);
  EXPECT_EQ(codeOf([&] { loadUrdf(dir / "mesh.urdf"); }), ErrorCode::FileNotFound);
  try {
    loadUrdf(dir / "mimic.urdf");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nosuch"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mimic.urdf"), std::string::npos) << e.what();
  }
}

TEST(Mjcf, shadow_hand_loads_with_ranges_and_tendon_couplings) {
  const KinematicTree tree = loadMjcf(test::datasets() / "hands/shadow/right_hand.xml");
  // 24 hinge joints; the J1s of FF/MF/RF/LF follow their J2s through fixed tendons.
  EXPECT_EQ(tree.numDofs(), 20);
  for (const char* f : {"FF", "MF", "RF", "LF"}) {
    const int j1 = tree.jointIndex(std::string("rh_") + f + "J1");
    ASSERT_GE(j1, 0);
    EXPECT_EQ(tree.joints()[j1].mimic_joint, std::string("rh_") + f + "J2");
    EXPECT_DOUBLE_EQ(tree.drive(j1).multiplier, 1.0);
  }
  const int ffj3 = tree.dofIndex("rh_FFJ3");
  EXPECT_NEAR(tree.lowerLimits()[ffj3], -0.261799, 1e-6);
  EXPECT_NEAR(tree.upperLimits()[ffj3], 1.5708, 1e-6);
  const Link& distal = tree.links()[tree.linkIndex("rh_ffdistal")];
  EXPECT_FALSE(distal.collisions.empty());
  EXPECT_FALSE(distal.visuals.empty());
}

TEST(Mjcf, joint_equality_becomes_a_mimic_and_ball_joints_are_refused) {
  const auto dir = test::tempDir("mjcf");
  test::writeFile(dir / "coupled.xml",
                  "<mujoco><worldbody><body name='a'><joint name='j1' type='hinge' axis='0 0 1' range='-1 1' limited='true'/>"
                  "<geom type='box' size='.01 .01 .01'/><body name='b' pos='0 0 .05'><joint name='j2' type='hinge' axis='1 0 0' "
                  "range='-1 1' limited='true'/><geom type='capsule' size='.01 .02'/></body></body></worldbody>"
                  "<equality><joint joint1='j2' joint2='j1' polycoef='0.1 2 0 0 0'/></equality></mujoco>");
  const KinematicTree tree = loadMjcf(dir / "coupled.xml");
  EXPECT_EQ(tree.numDofs(), 1);
  const int j2 = tree.jointIndex("j2");
  EXPECT_EQ(tree.joints()[j2].mimic_joint, "j1");
  EXPECT_DOUBLE_EQ(tree.drive(j2).multiplier, 2.0);
  EXPECT_DOUBLE_EQ(tree.drive(j2).offset, 0.1);

  test::writeFile(dir / "ball.xml",
                  "<mujoco><worldbody><body name='a'><joint name='b' type='ball'/><geom type='sphere' size='.01'/></body>"
                  "</worldbody></mujoco>");
  EXPECT_EQ(codeOf([&] { loadMjcf(dir / "ball.xml"); }), ErrorCode::Unsupported);
  test::writeFile(dir / "broken.xml", "<mujoco><worldbody><body name='a'></mujoco>");
  EXPECT_EQ(codeOf([&] { loadMjcf(dir / "broken.xml"); }), ErrorCode::ParseError);
  EXPECT_EQ(codeOf([&] { loadMjcf(dir / "missing.xml"); }), ErrorCode::FileNotFound);
}

TEST(RobotDescription, picks_the_loader_from_the_file) {
  EXPECT_EQ(loadRobotDescription(test::datasets() / "hands/shadow/right_hand.xml").numDofs(), 20);
  EXPECT_EQ(loadRobotDescription(test::datasets() / "hands/barrett/bh282.urdf").numDofs(), 4);
  EXPECT_EQ(codeOf([&] { loadRobotDescription("hand.step"); }), ErrorCode::InvalidArgument);
}

TEST(Mjcf, the_robotiq_2f85_linkage_loads_unchanged_and_its_pads_follow_mujocos_own_solution_within_1mm) {
  // Menagerie's 2F-85 (shipped unchanged): a tendon splits the actuator between the two drivers, a joint
  // equality ties them (a cycle, once refused), and a connect constraint closes each four-bar. Read as one
  // driven DOF whose followers fit MuJoCo's settled linkage; checked here against MuJoCo driving the model
  // itself with its own actuator and constraints (gravity and contacts off), at nine openings.
  const auto path = test::datasets() / "hands/robotiq_2f85/2f85.xml";
  const KinematicTree tree = loadRobotDescription(path);
  ASSERT_EQ(tree.numDofs(), 1);
  EXPECT_EQ(tree.dofName(0), "left_driver_joint");
  const int right_pad = tree.linkIndex("right_pad"), left_pad = tree.linkIndex("left_pad");
  ASSERT_GE(right_pad, 0);
  ASSERT_GE(left_pad, 0);

  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  m->opt.gravity[0] = m->opt.gravity[1] = m->opt.gravity[2] = 0.0;
  m->opt.disableflags |= mjDSBL_CONTACT;
  mjData* d = mj_makeData(m);
  const int jl = mj_name2id(m, mjOBJ_JOINT, "left_driver_joint");
  const int br = mj_name2id(m, mjOBJ_BODY, "right_pad"), bl = mj_name2id(m, mjOBJ_BODY, "left_pad");
  KinematicData kd = tree.makeData();
  double worst = 0.0;
  for (int s = 0; s <= 8; ++s) {
    mj_resetData(m, d);
    d->ctrl[0] = 255.0 * s / 8.0;  // the actuator's range: 0 (open) to 255 (closed)
    for (int k = 0; k < 3000; ++k) mj_step(m, d);
    const double driver = d->qpos[m->jnt_qposadr[jl]];
    tree.forwardKinematics((Eigen::VectorXd(1) << driver).finished(), kd);
    for (const auto& [link, body] : {std::pair{right_pad, br}, std::pair{left_pad, bl}}) {
      const Vec3 mujoco(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
      worst = std::max(worst, (kd.T_root_link[static_cast<std::size_t>(link)].translation() - mujoco).norm());
    }
    if (s == 8) {
      EXPECT_GT(driver, 0.6);  // it did close
    }
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  EXPECT_LT(worst, 1e-3) << "pads off by " << worst * 1e3 << " mm";
}
