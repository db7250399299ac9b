#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"
#include "eigengrasp/core/error.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
const fs::path kData = fs::path(EIGENGRASP_SOURCE_DIR) / "tests/pipelines/data";
}

TEST(ReachCli, the_first_reachable_grasp_gets_a_trajectory_and_the_unreachable_one_a_reason) {
  const fs::path dir = test::tempDir("reach_cli");
  cli::ReachArgs a;
  a.scene = (kData / "reach_box.yaml").string();
  a.grasps = (kData / "reach_box_grasps.json").string();
  a.out = (dir / "t.json").string();
  a.render = (dir / "r.png").string();
  a.size = 96;
  ASSERT_EQ(cli::reachCommand(a), 0);
  std::ifstream f(a.out);
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["format"], "eigengrasp.reach/1");
  EXPECT_EQ(j["status"], "reached");
  ASSERT_EQ(j["tried"].size(), 2u);
  EXPECT_EQ(j["tried"][0]["status"], "no_ik");  // 0.9 m beyond the box
  EXPECT_EQ(j["tried"][1]["status"], "reached");
  ASSERT_EQ(j["reachable"].size(), 1u);
  const auto& t = j["reachable"][0];
  EXPECT_EQ(t["grasp"], 1);
  const auto& traj = t["trajectory"];
  EXPECT_EQ(traj["format"], "eigengrasp.trajectory/2");
  EXPECT_EQ(j["joint_names"].size(), traj["waypoints"][0]["q"].size());
  EXPECT_EQ(traj["waypoints"].front()["segment"], "preshape");
  EXPECT_EQ(traj["waypoints"].back()["segment"], "close");
  EXPECT_GT(t["duration_s"].get<double>(), 0.0);
  // JointTrajectory groups: the arm's 7 joints and the gripper's, with positions, velocities and
  // accelerations at every point, on one clock.
  EXPECT_EQ(traj["arm"]["joint_names"].size(), 7u);
  EXPECT_EQ(traj["hand"]["joint_names"].size(), j["joint_names"].size() - 7);
  ASSERT_GE(traj["arm"]["points"].size(), 2u);
  for (const auto& p : traj["arm"]["points"]) {
    EXPECT_EQ(p["positions"].size(), 7u);
    EXPECT_EQ(p["velocities"].size(), 7u);
    EXPECT_EQ(p["accelerations"].size(), 7u);
  }
  EXPECT_DOUBLE_EQ(traj["arm"]["points"].back()["time_from_start"].get<double>(), t["duration_s"].get<double>());
  // It reads back through the public API.
  std::ofstream(dir / "one.json") << traj.dump();
  const TimedTrajectory back = loadTrajectory(dir / "one.json");
  EXPECT_EQ(back.arm.points.size(), traj["arm"]["points"].size());
  EXPECT_EQ(back.hand.joint_names, traj["hand"]["joint_names"].get<std::vector<std::string>>());
  // The grasp palm is where the file put it, in the base frame (box at x = 0.5, z = 0.05).
  const auto& p = t["grasp_pose"]["T_base_palm"]["translation"];
  EXPECT_NEAR(p[0].get<double>(), 0.5, 1e-3);
  EXPECT_NEAR(p[2].get<double>(), 0.05 + 0.1234, 1e-3);
  EXPECT_TRUE(fs::file_size(a.render) > 1000);
}

TEST(ReachCli, no_reachable_grasp_is_exit_1_and_bad_input_an_error) {
  const fs::path dir = test::tempDir("reach_cli_bad");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  cli::ReachArgs a;
  a.scene = (kData / "reach_box.yaml").string();
  a.out = (dir / "t.json").string();
  a.grasps = write("far.json", R"({"hand": "panda_gripper", "grasps": [{"T_object_palm": {"translation": [2, 0, 0.2], "quaternion_wxyz": [0, 1, 0, 0]},
      "pre_grasp": {"panda_finger_joint1": 0.04}, "posture": {"panda_finger_joint1": 0.02}}]})");
  EXPECT_EQ(cli::reachCommand(a), 1);
  std::ifstream f(a.out);
  EXPECT_EQ(nlohmann::json::parse(f)["status"], "no_reachable_grasp");
  auto expectError = [&](cli::ReachArgs b, const std::string& needle) {
    try {
      cli::reachCommand(b);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  cli::ReachArgs b = a;
  b.grasps = write("hand.json", R"({"hand": "human20", "grasps": []})");
  expectError(b, "the grasps are for hand 'human20', not 'panda_gripper'");
  b.grasps = write("posture.json", R"({"hand": "panda_gripper", "grasps": [{"T_object_palm": {"translation": [0, 0, 0.2], "quaternion_wxyz": [0, 1, 0, 0]},
      "pre_grasp": {}, "posture": {}}]})");
  expectError(b, "no value for joint 'panda_finger_joint1'");
  b.grasps = write("broken.json", "{\"grasps\": [");
  expectError(b, "malformed JSON");
  b.grasps = (kData / "reach_box_grasps.json").string();
  b.scene = write("notarget.yaml", "arm: panda\nhand: panda_gripper\nobjects: [{name: a, box: [0.1, 0.1, 0.1]}]\ntarget: mug\n");
  expectError(b, "target: no object named 'mug'");
  b.scene = write("nan.yaml", "arm: panda\nhand: panda_gripper\nobjects: [{name: a, box: [0.1, .nan, 0.1]}]\ntarget: a\n");
  expectError(b, "not finite");
  b.scene = write("noarm.yaml", "arm: robonaut\nobjects: [{name: a, box: [0.1, 0.1, 0.1]}]\ntarget: a\n");
  expectError(b, "no such arm");
  b.scene = (kData / "reach_box.yaml").string();
  b.planner = "Teleport";
  expectError(b, "unknown planner 'Teleport'");
}

TEST(ReachScene, the_table_box_comes_from_the_segmented_plane_of_a_kinect_frame) {
  const PointCloud cloud = loadPointCloud(fs::path(EIGENGRASP_DATASETS_DIR) / "scenes/kinect_milk/scan.pcd");
  const TabletopResult seg = segmentTabletop(cloud);
  ASSERT_EQ(seg.status, TabletopResult::Status::Ok) << seg.reason;
  std::vector<Vec3> pts;
  for (int i : seg.sample) pts.push_back(cloud.points[static_cast<std::size_t>(i)]);
  const Transform T_base_cloud = makeTransform(Vec3(0.2, -0.1, 0.9), Eigen::AngleAxisd(2.0, Vec3(1, 0, 0)).toRotationMatrix());
  const SceneObject t = tableFromPlane(seg.plane.normal, seg.plane.d, pts, T_base_cloud);
  EXPECT_TRUE(t.box);
  EXPECT_NEAR(t.size.z(), 0.02, 1e-12);
  EXPECT_GT(t.size.x(), 0.3);  // the frame sees a table more than 30 cm across
  // The box's top face is the plane: its +z face centre is on it, its z axis the plane's normal.
  const Transform T_cloud_box = T_base_cloud.inverse(Eigen::Isometry) * t.T_base_object;
  const Vec3 top = T_cloud_box * Vec3(0, 0, 0.5 * t.size.z());
  EXPECT_NEAR(seg.plane.signedDistance(top), 0.0, 1e-9);
  EXPECT_NEAR((T_cloud_box.linear().col(2) - seg.plane.normal).norm(), 0.0, 1e-9);
  // Every table point (within 1 cm of the plane) lies over the box's top face.
  int inside = 0, on = 0;
  for (const Vec3& p : pts) {
    if (std::abs(seg.plane.signedDistance(p)) > 0.01) continue;
    ++on;
    const Vec3 q = T_cloud_box.inverse(Eigen::Isometry) * p;
    inside += std::abs(q.x()) <= 0.5 * t.size.x() + 1e-9 && std::abs(q.y()) <= 0.5 * t.size.y() + 1e-9;
  }
  EXPECT_EQ(inside, on);
  EXPECT_THROW(tableFromPlane(Vec3::UnitZ(), 0.0, {Vec3(0, 0, 5)}, Transform::Identity()), Error);
}
