#include <gtest/gtest.h>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/robot_description.hpp"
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
