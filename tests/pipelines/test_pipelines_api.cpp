// The pipeline as a library: typed outcomes, values returned, files through the public API.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/pipelines/eval.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/localize_cloud.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"
#include "eigengrasp/pipelines/run.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
const fs::path kScene = fs::path(EIGENGRASP_SOURCE_DIR) / "datasets/scenes/tabletop/run.yaml";
}

TEST(RunScene, the_bundled_scene_returns_its_values_and_a_typed_outcome) {
  RunScene sc = loadRunScene(kScene);
  sc.budget = 60.0, sc.max_steps = 200000;  // each plan round bounded by steps, not the clock
  const RunResult r = runScene(sc);
  ASSERT_EQ(r.outcome, RunOutcome::Reached) << r.reason;
  for (const auto& s : r.stages) EXPECT_EQ(s.status, StageStatus::Ok) << toString(s.stage) << ": " << s.reason;
  EXPECT_EQ(r.target, "mug");
  ASSERT_NE(r.chosenGrasp(), nullptr);
  EXPECT_TRUE(r.reach.ok());
  ASSERT_TRUE(r.scene.has_value());
  // The chosen grasp's approach was found while planning and passed on (the accept filter's result).
  EXPECT_TRUE(std::any_cast<std::shared_ptr<const ReachResult>>(&r.chosenGrasp()->accepted) != nullptr);
  // The reach ends at the chosen grasp's palm, in the world.
  KinematicData d = r.scene->arm->tree().makeData();
  const Transform T = r.scene->arm->T_base_palm(r.reach.q_grasp, d);
  EXPECT_LT((T.translation() - (r.scene->T_world_target() * r.chosenGrasp()->T_object_palm).translation()).norm(),
            2e-3);
}

TEST(RunScene, outcomes_are_enums_not_texts_and_a_cancel_is_stopped) {
  RunScene sc = loadRunScene(kScene);
  sc.target_name = "banana";
  EXPECT_EQ(runScene(sc).outcome, RunOutcome::TargetNotInView);
  sc = loadRunScene(kScene);
  auto flag = std::make_shared<std::atomic<bool>>(true);
  const RunResult stopped = runScene(sc, {}, TerminationCondition::cancelled(flag));
  EXPECT_EQ(stopped.outcome, RunOutcome::Stopped) << stopped.reason;
  // From a cloud, a cancel stops the localization between clusters: a partial object list is never
  // planned among (an object left out would be no obstacle to the reach).
  const RunResult cloud =
      runScene(loadRunScene(fs::path(EIGENGRASP_SOURCE_DIR) / "datasets/scenes/kinect_milk/run.yaml"), {},
               TerminationCondition::cancelled(flag));
  EXPECT_EQ(cloud.outcome, RunOutcome::Stopped) << cloud.reason;
  EXPECT_EQ(cloud.stage(RunStage::Localize).status, StageStatus::Stopped);
  RunScene bad;
  const RunResult missing = runScene(fs::path("/no/such/run.yaml"), bad);
  EXPECT_EQ(missing.outcome, RunOutcome::BadInput);
  EXPECT_EQ(missing.stage(RunStage::Load).status, StageStatus::BadInput);
  EXPECT_NE(missing.reason.find("/no/such/run.yaml"), std::string::npos) << missing.reason;
}

TEST(ReachScene, an_object_on_a_table_stands_on_its_top_and_the_approach_travels_with_the_grasp) {
  // (the human hand on the Panda: the parallel gripper's two point contacts cannot close on a can, issue 17)
  const auto arm = std::make_shared<const ArmModel>(ArmModel::load(resolveArmFile("panda"), "human20"));
  const auto mesh = std::make_shared<const Mesh>(loadMesh(resolveObjectFile("soup_can")).mesh);
  const ReachScene s = ReachScene::objectOnTable(arm, "can", mesh, Vec3(0.5, 0.1, 0.0), 0.3);
  ASSERT_NE(s.table(), nullptr);
  double low = 1e9;
  for (const Vec3& v : mesh->vertices()) low = std::min(low, (s.T_world_target() * v).z());
  EXPECT_NEAR(low, 0.0, 1e-9);
  const SceneObject& t = *s.table();
  EXPECT_NEAR((t.T_base_object * Vec3(0, 0, 0.5 * t.size.z())).z(), -0.001, 1e-12);  // its top 1 mm under the object
  const auto plane = tableSupport(s);
  ASSERT_TRUE(plane.has_value());
  // The approach test keeps the approach on a kept grasp; reachGoal passes it on.
  const auto world = std::make_shared<const CollisionWorld>(s.world());
  PlannerOptions o;
  o.threads = 1, o.max_grasps = 1;
  o.support_planes.push_back(*plane);
  o.accept = approachTest(world, s, ReachOptions{});
  const PlanResult r =
      GraspPlanner(arm->hand(), mesh, o)
          .plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
  ASSERT_FALSE(r.grasps.empty()) << r.reason;
  const ReachGoal g = reachGoal(s, r.grasps[0]);
  ASSERT_NE(g.approach, nullptr);
  EXPECT_TRUE(g.approach->ok());
  EXPECT_THROW(ReachScene::objectOnTable(arm, "x", nullptr, Vec3::Zero()), Error);
}

TEST(ReachScene, the_approach_cone_points_from_the_shoulder_and_the_robot_world_is_built_once) {
  const auto arm = std::make_shared<const ArmModel>(ArmModel::load(resolveArmFile("panda"), "human20"));
  EXPECT_LT((arm->shoulder() - Vec3(0.0, 0.0, 0.333)).norm(), 1e-9);  // the Panda's second joint, at home
  const auto mesh = std::make_shared<const Mesh>(loadMesh(resolveObjectFile("soup_can")).mesh);
  const ReachScene s = ReachScene::objectOnTable(arm, "can", mesh, Vec3(0.5, 0.1, 0.0), 0.3);
  const ApproachCone cone = approachConeFrom(s, 1.0);
  const Vec3 line = (s.T_world_target() * mesh->centerOfMass() - arm->shoulder()).normalized();
  EXPECT_LT((s.T_world_target().linear() * cone.axis - line).norm(), 1e-9);  // the cone is in the target's frame
  EXPECT_EQ(cone.half_angle, 1.0);
  EXPECT_THROW(approachConeFrom(s, 0.0), Error);
  EXPECT_THROW(approachConeFrom(s, 3.5), Error);
  // A world built on a copy of the robot's world answers as one built from scratch, and the copy leaves
  // the robot's world without objects.
  const CollisionWorld robot(arm);
  const CollisionWorld shared = s.world(robot), fresh = s.world();
  EXPECT_EQ(robot.numObjects(), 0);
  ASSERT_EQ(shared.numObjects(), fresh.numObjects());
  std::mt19937 rng(5);
  KinematicData data = arm->tree().makeData();
  int colliding = 0;
  for (int i = 0; i < 200; ++i) {
    Eigen::VectorXd q = arm->home();
    for (int k = 0; k < arm->armDofs(); ++k)
      q[k] = std::uniform_real_distribution<double>(arm->tree().lowerLimits()[k], arm->tree().upperLimits()[k])(rng);
    const bool a = shared.isValid(q, data), b = fresh.isValid(q, data);
    EXPECT_EQ(a, b);
    colliding += !a;
  }
  EXPECT_GT(colliding, 0);  // some random configurations hit the table: the comparison sees collisions
  const auto other = std::make_shared<const ArmModel>(ArmModel::load(resolveArmFile("panda"), "human20"));
  EXPECT_THROW(s.world(CollisionWorld(other)), Error);
}

TEST(LocalizeCloud, unknown_objects_are_completed_down_to_the_table_and_the_milk_is_confirmed_by_the_view) {
  // The real Kinect frame: each cluster no model fits becomes the hull of its seen points and their drop
  // onto the table (said so in `completion`): its lowest point on the table, its volume more than the
  // seen points' hull alone. The milk's pose is confirmed by the view, and no refuted fit is an object.
  const fs::path dir = fs::path(EIGENGRASP_SOURCE_DIR) / "datasets/scenes/kinect_milk";
  const PointCloud cloud = loadPointCloud(dir / "scan.pcd");
  const CloudObjects found = localizeCloud(cloud, loadCloudModels((dir / "models").string()), true);
  ASSERT_EQ(found.seg.status, TabletopResult::Status::Ok);
  const Plane& plane = found.seg.plane;
  int hulls = 0, milk = 0;
  for (const LocalizedObject& o : found.objects) {
    if (o.reconstructed) {
      ++hulls;
      EXPECT_EQ(o.completion, "extruded_to_table");
      double lowest = 1e9;
      for (const Vec3& v : o.mesh->vertices())
        lowest = std::min(lowest, std::abs(plane.signedDistance(o.T_camera_object * v)) / plane.normal.norm());
      EXPECT_LT(lowest, 0.002) << o.id;
      std::vector<Vec3> seen;
      for (int i : found.seg.clusters[static_cast<std::size_t>(o.cluster)])
        seen.push_back(cloud.points[static_cast<std::size_t>(i)]);
      EXPECT_GT(o.mesh->volume(), convexHullMesh(seen).volume()) << o.id;
    } else {
      ++milk;
      EXPECT_EQ(o.name, "milk");
      EXPECT_GT(o.confidence, 0.9);
    }
  }
  EXPECT_EQ(milk, 1);
  EXPECT_GE(hulls, 5);
  for (const ClusterReport& c : found.clusters)
    for (const RegistrationAttempt& a : c.registration) {
      if (a.checked && !a.check.ok()) {
        EXPECT_FALSE(a.ok) << "cluster " << c.index;
      }
      if (!a.ok) {
        EXPECT_FALSE(a.reason.empty()) << "cluster " << c.index;
      }
    }
}

TEST(LocalizeCloud, the_same_objects_and_reports_for_any_number_of_workers) {
  // Each cluster's registration draws from its own seeded generator: one worker or three give the same
  // objects, poses and per-cluster reports, in the clusters' order.
  const fs::path dir = fs::path(EIGENGRASP_SOURCE_DIR) / "datasets/scenes/kinect_milk";
  const PointCloud cloud = loadPointCloud(dir / "scan.pcd");
  const std::vector<CloudModel> models = loadCloudModels((dir / "models").string());
  const CloudObjects one = localizeCloud(cloud, models, true, {}, TerminationCondition::never(), 1);
  const CloudObjects three = localizeCloud(cloud, models, true, {}, TerminationCondition::never(), 3);
  ASSERT_EQ(one.objects.size(), three.objects.size());
  for (std::size_t i = 0; i < one.objects.size(); ++i) {
    EXPECT_EQ(one.objects[i].id, three.objects[i].id);
    EXPECT_TRUE(one.objects[i].T_camera_object.isApprox(three.objects[i].T_camera_object, 1e-12)) << one.objects[i].id;
  }
  ASSERT_EQ(one.clusters.size(), three.clusters.size());
  for (std::size_t k = 0; k < one.clusters.size(); ++k) {
    EXPECT_EQ(one.clusters[k].index, static_cast<int>(k));
    ASSERT_EQ(one.clusters[k].registration.size(), three.clusters[k].registration.size());
    for (std::size_t a = 0; a < one.clusters[k].registration.size(); ++a) {
      EXPECT_EQ(one.clusters[k].registration[a].ok, three.clusters[k].registration[a].ok);
      EXPECT_EQ(one.clusters[k].registration[a].reason, three.clusters[k].registration[a].reason);
      EXPECT_DOUBLE_EQ(one.clusters[k].registration[a].fitness, three.clusters[k].registration[a].fitness);
    }
  }
  // The milk's symmetry is made by the first call and kept with the model: the second call's is the same.
  for (std::size_t i = 0; i < one.objects.size(); ++i)
    if (!one.objects[i].reconstructed && !one.objects[i].symmetry->open_in_view) {
      EXPECT_EQ(one.objects[i].symmetry.get(), three.objects[i].symmetry.get()) << one.objects[i].id;
    }
  EXPECT_THROW(localizeCloud(cloud, models, true, {}, TerminationCondition::never(), -1), Error);
  // A stop before the first cluster: none tried, and the reason typed.
  const CloudObjects stopped = localizeCloud(cloud, models, true, {}, TerminationCondition::stepLimit(0), 2);
  EXPECT_TRUE(stopped.clusters.empty());
  EXPECT_EQ(stopped.stopped, StopReason::Steps);
}

namespace {
// A mug-like model (a 4 × 10 cm cylinder under a 3 cm conical lid, a 1.5 × 2 × 5 cm handle) standing on a table at a
// yaw, seen by a 640 × 480 pinhole camera (f = 525 px) 0.75 m away and 40° above the table; the cloud in the camera's
// frame (noise-free), and the mug's true pose in it.
Mesh mugMesh() {
  Mesh m = makeCylinder(0.04, 0.1, 96).transformed(makeTransform(Vec3(0, 0, 0.05), Mat3::Identity()));
  m.append(makeCone(0.04, 0.03, 96)
               .transformed(makeTransform(Vec3(0, 0, 0.115), Mat3::Identity())));  // a lid: it does not flip
  m.append(makeBox(Vec3(0.02, 0.015, 0.05))
               .transformed(makeTransform(Vec3(0.05, 0.0, 0.065), Mat3::Identity())));  // high: no flip carries it
  return m;
}
struct MugShot {
  std::shared_ptr<const Mesh> mug;
  PointCloud cloud;
  Transform T_camera_mug;
  explicit MugShot(double yaw, Mesh m = mugMesh())
      : MugShot(makeTransform(Vec3::Zero(), Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix()), std::move(m)) {}
  MugShot(const Transform& T_world_mug, Mesh m) {
    mug = std::make_shared<const Mesh>(std::move(m));
    const Vec3 eye(0.0, -0.75 * std::cos(0.7), 0.75 * std::sin(0.7));
    const Vec3 zc = (Vec3(0, 0, 0.05) - eye).normalized(), xc = zc.cross(Vec3::UnitZ()).normalized(), yc = zc.cross(xc);
    Mat3 Rc;
    Rc << xc, yc, zc;
    const Transform T_world_camera = makeTransform(eye, Rc);
    T_camera_mug = T_world_camera.inverse(Eigen::Isometry) * T_world_mug;
    Scene scene;
    scene.addBody(std::make_shared<const Mesh>(
        makeBox(Vec3(1.0, 1.0, 0.02)).transformed(makeTransform(Vec3(0, 0, -0.01), Mat3::Identity()))));
    scene.addBody(mug, T_world_mug);
    scene.commit();
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const Vec3 d = Vec3((u - 319.5) / 525.0, (v - 239.5) / 525.0, 1.0).normalized();
        const RayHit h = scene.castRay({eye, Rc * d, 0.0, 3.0});
        if (h.hit) cloud.points.push_back(h.t * d);
      }
  }
  CloudModel model() const {
    PointCloud samples = sampleSurface(*mug, 0.003);
    return CloudModel{
        "mug",   "mug.obj", std::move(samples), mug, 0.16, std::make_shared<const PoseVerifier>(mug), false, nullptr,
        nullptr, nullptr};
  }
  // The one object localizeCloud finds in the shot (a default one when it finds another number: a
  // failure), and its turn from the truth up to the symmetry it reports.
  std::pair<LocalizedObject, double> found() const {
    const CloudObjects r = localizeCloud(cloud, {model()}, false);
    EXPECT_EQ(r.objects.size(), 1u);
    if (r.objects.size() != 1 || !r.objects[0].symmetry) return {LocalizedObject{}, M_PI};
    const LocalizedObject& o = r.objects[0];
    return {o, rotationErrorUpToSymmetry(*o.symmetry, o.T_camera_object.linear(), T_camera_mug.linear())};
  }
};
}  // namespace

TEST(LocalizeCloud, the_view_decides_a_mugs_turn_or_says_it_cannot) {
  // The handle in view: the pose is the true one (a fit of the body alone would leave the turn to
  // chance), and the model's symmetry is none. The handle hidden behind the body: the pose is either
  // right or reported with the turn about the axis open, never a wrong turn passed as known.
  const ModelSymmetry own = detectSymmetry(*MugShot(0.0).mug);
  EXPECT_EQ(own.kind(), SymmetryKind::None) << own.describe();
  ASSERT_TRUE(own.near_axis.has_value());
  for (const double yaw : {-1.2, -2.0, 1.57}) {
    const MugShot shot(yaw);
    const auto [o, turn] = shot.found();
    ASSERT_NE(o.symmetry, nullptr) << "yaw " << yaw;
    EXPECT_LT(turn, 5.0 * M_PI / 180.0) << "yaw " << yaw << ": " << o.symmetry->describe();
    EXPECT_LT((o.T_camera_object * Vec3(0, 0, 0.05) - shot.T_camera_mug * Vec3(0, 0, 0.05)).norm(), 0.005)
        << "yaw " << yaw;
    if (yaw == 1.57)
      EXPECT_TRUE(o.symmetry->open_in_view || turn < 5.0 * M_PI / 180.0);  // hidden: open, or right
    else
      EXPECT_FALSE(o.symmetry->open_in_view) << "yaw " << yaw << ": the handle is in view";
  }
}

TEST(LocalizeCloud, a_turn_that_would_sink_into_the_table_is_no_pose) {
  // The mug lying on its side across the view, its handle away from the camera and 30° down: hidden
  // behind the body. Turned about its axis until the handle points into the table, the model fits the
  // cloud as well and the view cannot refute it (the table hides what sinks into it); a solid table rules
  // it out. The pose is right or reported with the turn open, and the placed model stays on the table.
  Mat3 R;
  R.col(2) = Vec3::UnitX();                                           // the axis across the view
  R.col(0) = Vec3(0.0, std::cos(M_PI / 6.0), -std::sin(M_PI / 6.0));  // the handle: away, 30° down
  R.col(1) = R.col(2).cross(R.col(0));
  const MugShot shot(makeTransform(Vec3(-0.065, 0.0, 0.04), R), mugMesh());
  const auto [o, turn] = shot.found();
  ASSERT_NE(o.symmetry, nullptr);
  EXPECT_TRUE(turn < 5.0 * M_PI / 180.0 || o.symmetry->open_in_view)
      << "turned " << turn * 180.0 / M_PI << "°: " << o.symmetry->describe();
  EXPECT_LT((o.T_camera_object * Vec3(0, 0, 0.05) - shot.T_camera_mug * Vec3(0, 0, 0.05)).norm(), 0.005);
  // The table's top in the camera frame is the world's z = 0: the placed mug reaches no more than 1 cm below.
  const Transform T_world_camera =
      makeTransform(Vec3(-0.065, 0.0, 0.04), R) * shot.T_camera_mug.inverse(Eigen::Isometry);
  double low = 1e9;
  for (const Vec3& v : shot.mug->vertices()) low = std::min(low, (T_world_camera * o.T_camera_object * v).z());
  EXPECT_GT(low, -0.01);
}

TEST(LocalizeCloud, a_turn_by_a_near_symmetry_the_view_cannot_tell_is_reported_open) {
  // A 6 × 6 × 8 cm block standing on the table with a 2 × 2 × 1 cm knob in the middle of one side: its
  // own symmetry is the half turn about the knob's axis; its near-symmetries (a tenth of the surface may
  // break them) are the square prism's 8 turns. The knob in view: the pose is the true one, not open.
  // The knob hidden: the pose is right, or reported up to the near-symmetries (open in this view).
  Mesh block = makeBox(Vec3(0.06, 0.06, 0.08)).transformed(makeTransform(Vec3(0, 0, 0.04), Mat3::Identity()));
  block.append(makeBox(Vec3(0.01, 0.02, 0.02)).transformed(makeTransform(Vec3(0.035, 0.0, 0.04), Mat3::Identity())));
  const ModelSymmetry own = detectSymmetry(block);
  ASSERT_EQ(own.kind(), SymmetryKind::Discrete) << own.describe();
  SymmetryOptions loose;
  loose.outlier_share = 0.10;
  ASSERT_GT(detectSymmetry(block, loose).rotations.size(), own.rotations.size());
  for (const double yaw :
       {-1.57, 0.9,
        1.2}) {  // the camera is on −y: the knob (+x) turned towards it, then away (wrong turns without the check)
    const MugShot shot(yaw, block);
    const auto [o, turn] = shot.found();
    ASSERT_NE(o.symmetry, nullptr) << "yaw " << yaw;
    EXPECT_LT(turn, 5.0 * M_PI / 180.0) << "yaw " << yaw << ": " << o.symmetry->describe();
    if (yaw < 0) {
      EXPECT_FALSE(o.symmetry->open_in_view) << "the knob is in view";
    } else {
      EXPECT_TRUE(o.symmetry->open_in_view ||
                  rotationErrorUpToSymmetry(own, o.T_camera_object.linear(), shot.T_camera_mug.linear()) <
                      5.0 * M_PI / 180.0);
    }
  }
}

TEST(EvalRow, a_row_reads_back_by_column_name_in_any_order) {
  TrialRow r;
  r.trial = "human20/mug/0.50/3", r.hand = "human20", r.object = "mug", r.sigma = 0.5, r.seed = 3;
  r.found = true, r.time_found = 0.0125, r.time_evaluated = 0.0131, r.epsilon = 0.21, r.volume = 0.003, r.steps = 812,
  r.candidates = 40;
  r.T_object_palm = makeTransform(Vec3(0.01, -0.02, 0.15), Eigen::AngleAxisd(0.4, Vec3(0, 1, 0)).toRotationMatrix());
  r.posture = Eigen::VectorXd::LinSpaced(5, 0.1, 0.5);
  r.reached = true, r.reach_seconds = 0.4, r.reach_status = "reached";
  r.closing_start = r.posture * 0.8, r.squeeze = r.posture * 1.2, r.squeeze_recipe = "balanced",
  r.force_plan = "planned";
  r.grip = 3.25, r.margin = 1.5, r.forces = {Vec3(0.1, 0.2, 0.3), Vec3(-0.1, -0.2, -0.3)};
  const std::vector<std::string> header = TrialRow::columns();
  const TrialRow same = TrialRow::fromCsv(header, r.csvLine(), "test");
  EXPECT_EQ(same.trial, r.trial);
  EXPECT_DOUBLE_EQ(same.sigma, 0.5);
  EXPECT_NEAR(same.time_found, r.time_found, 1e-12);
  EXPECT_TRUE(same.T_object_palm.isApprox(r.T_object_palm, 1e-8));
  EXPECT_TRUE(same.posture.isApprox(r.posture, 1e-9));
  ASSERT_TRUE(same.reached.has_value());
  EXPECT_TRUE(*same.reached);
  EXPECT_TRUE(same.squeeze.isApprox(r.squeeze, 1e-9));
  EXPECT_TRUE(same.closing_start.isApprox(r.closing_start, 1e-9));
  EXPECT_EQ(same.squeeze_recipe, "balanced");
  EXPECT_EQ(same.force_plan, "planned");
  EXPECT_DOUBLE_EQ(same.grip, 3.25);
  EXPECT_DOUBLE_EQ(same.margin, 1.5);
  ASSERT_EQ(same.forces.size(), 2u);
  EXPECT_TRUE(same.forces[1].isApprox(r.forces[1], 1e-9));
  // Shuffle the columns and add one: the same row.
  std::vector<std::size_t> order(header.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = order.size() - 1 - i;
  std::vector<std::string> cells;
  {
    std::string line = r.csvLine(), x;
    std::stringstream ss(line);
    while (std::getline(ss, x, ',')) cells.push_back(x);
    while (cells.size() < header.size()) cells.emplace_back();
  }
  std::vector<std::string> h2{"note"};
  std::string l2 = "hello";
  for (std::size_t i : order) h2.push_back(header[i]), l2 += "," + cells[i];
  const TrialRow shuffled = TrialRow::fromCsv(h2, l2, "test");
  EXPECT_EQ(shuffled.csvLine(), r.csvLine());
  // A missing column, or a malformed number, names itself.
  try {
    TrialRow::fromCsv({"trial", "hand"}, "a,b", "f.csv:2");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("f.csv:2"), std::string::npos) << e.what();
  }
  std::string broken = r.csvLine();
  broken.replace(broken.find("812"), 3, "8x2");
  EXPECT_THROW(TrialRow::fromCsv(header, broken, "f.csv:3"), Error);
  TrialRow short_squeeze = r;  // a squeeze that does not match the posture
  short_squeeze.squeeze = r.squeeze.head(3);
  EXPECT_THROW(TrialRow::fromCsv(header, short_squeeze.csvLine(), "f.csv:4"), Error);
  // No reach: empty cells, read back as none.
  TrialRow n = r;
  n.reached.reset();
  EXPECT_FALSE(TrialRow::fromCsv(header, n.csvLine(), "t").reached.has_value());
}

TEST(Eval, trials_reproduce_and_the_report_leaves_the_working_directory_alone) {
  const fs::path dir = test::tempDir("eval_api");
  std::ofstream(dir / "d.yaml")
      << "objects: [soup_can]\nhands: [human20]\nsigmas: [none, 0.5]\nseeds: 2\nmax_steps: 3000\nbudget: 60\n";
  const EvalDataset d = loadEvalDataset(dir / "d.yaml");
  const auto trials = evalTrials(d);
  ASSERT_EQ(trials.size(), 4u);
  EXPECT_EQ(evalTrials(d, 1, 2).size(), 2u);
  EXPECT_EQ(evalTrials(d, 1, 2)[0].id(), trials[1].id());
  EXPECT_THROW(evalTrials(d, 2, 2), Error);
  const Evaluator a(d), b(d);
  for (const auto& t : trials) {
    const TrialRow x = runTrial(a, t), y = runTrial(b, t);
    EXPECT_EQ(x.found, y.found) << t.id();
    EXPECT_EQ(x.steps, y.steps) << t.id();
    EXPECT_TRUE(x.T_object_palm.isApprox(y.T_object_palm, 1e-12)) << t.id();
  }
  const fs::path cwd = fs::current_path();
  EvalOptions o;
  o.out = dir / "out";
  o.workers = 2;
  const EvalSummary s = runEval(d, o);
  EXPECT_EQ(s.ran, 4);
  EXPECT_EQ(fs::current_path(), cwd);
  EXPECT_TRUE(fs::exists(dir / "out" / "success.png"));
  EXPECT_EQ(readTrials(dir / "out" / "trials.csv").size(), 4u);
  // A rerun resumes: nothing left to do.
  EXPECT_EQ(runEval(d, o).ran, 0);
}

TEST(MoveItGrasps, each_grasp_has_the_fields_of_moveit_msgs_grasp) {
  const HandModel hand = HandModel::load(resolveHandFile("panda_gripper"));
  const Transform T = makeTransform(Vec3(0.1, 0.0, 0.2), Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix());
  MoveItGraspOptions o;
  o.frame_id = "panda_link0";
  o.T_frame_object = makeTransform(Vec3(0.5, 0, 0), Mat3::Identity());
  PlannedGrasp pg;
  pg.T_object_palm = T;
  pg.pre_grasp = hand.openPosture();
  pg.posture = hand.openPosture() * 0.5;
  pg.quality.epsilon = 0.12;
  pg.squeeze.posture = hand.openPosture() * 0.4;
  pg.squeeze.torques = Eigen::VectorXd::Constant(hand.postureSize(), 3.5);
  pg.squeeze.forces = {Vec3(0, 0, 4.0), Vec3(0, 0, -2.0)};
  const auto j = nlohmann::json::parse(moveItGraspsJson(hand, {pg}, "can", o));
  const auto& g = j["grasps"][0];
  for (const char* key :
       {"id", "pre_grasp_posture", "grasp_posture", "grasp_pose", "grasp_quality", "pre_grasp_approach",
        "post_grasp_retreat", "post_place_retreat", "max_contact_force", "allowed_touch_objects"})
    EXPECT_TRUE(g.contains(key)) << key;
  EXPECT_NEAR(g["grasp_pose"]["pose"]["position"]["x"].get<double>(), 0.6, 1e-12);
  // The approach is the hand's approach axis in the frame; unit length.
  const auto& v = g["pre_grasp_approach"]["direction"]["vector"];
  const Vec3 dir(v["x"], v["y"], v["z"]);
  EXPECT_NEAR(dir.norm(), 1.0, 1e-12);
  EXPECT_NEAR((dir - (o.T_frame_object * T).linear() * hand.T_palm_approach().linear().col(2)).norm(), 0.0, 1e-12);
  EXPECT_EQ(g["grasp_posture"]["joint_names"], nlohmann::json(hand.postureJoints()));
  // The approach posture, then touching and the squeeze with its efforts, in time.
  EXPECT_EQ(g["pre_grasp_posture"]["points"][0]["positions"][0].get<double>(), pg.pre_grasp[0]);
  const auto& points = g["grasp_posture"]["points"];
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0]["positions"][0].get<double>(), pg.posture[0]);
  EXPECT_FALSE(points[0].contains("effort"));
  EXPECT_EQ(points[1]["positions"][0].get<double>(), pg.squeeze.posture[0]);
  EXPECT_EQ(points[1]["effort"][0].get<double>(), 3.5);
  EXPECT_GT(points[1]["time_from_start"].get<double>(), points[0]["time_from_start"].get<double>());
  EXPECT_NEAR(g["max_contact_force"].get<double>(), o.force_allowance * 4.0, 1e-12);
  // Without a squeeze: one point, no force limit.
  PlannedGrasp bare = pg;
  bare.squeeze = {};
  const auto b = nlohmann::json::parse(moveItGraspsJson(hand, {bare}, "can", o))["grasps"][0];
  EXPECT_EQ(b["grasp_posture"]["points"].size(), 1u);
  EXPECT_EQ(b["max_contact_force"].get<double>(), 0.0);
  PlannedGrasp wrong = pg;
  wrong.posture = Eigen::VectorXd::Zero(hand.postureSize() + 1);
  EXPECT_THROW(moveItGraspsJson(hand, {wrong}, "can", o), Error);
}

namespace eigengrasp {
TEST(PlanFor, physics_is_the_simulations_friction_on_its_shape_with_an_epsilon_bound_lower_for_parallel_jaws) {
  const HandModel barrett = HandModel::load(resolveHandFile("barrett"));
  const HandModel jaw = HandModel::load(resolveHandFile("panda_gripper"));
  const PlanProfile p = planProfile(PlanFor::Physics, barrett);
  EXPECT_EQ(p.closure_friction, 0.6);
  EXPECT_EQ(p.min_epsilon, 0.05);
  EXPECT_EQ(p.plan_on, PlanOn::Hulls);
  const PlanProfile j = planProfile(PlanFor::Physics, jaw);
  EXPECT_EQ(j.closure_friction, 0.6);
  EXPECT_EQ(j.min_epsilon, 0.02);
  EXPECT_EQ(j.plan_on, PlanOn::Hulls);
  const PlanProfile g = planProfile(PlanFor::Geometry, barrett);
  EXPECT_EQ(g.closure_friction, 0.0);
  EXPECT_EQ(g.min_epsilon, 0.0);
  EXPECT_EQ(g.plan_on, PlanOn::Mesh);
  PlanProfileOverrides o;
  o.min_epsilon = 0.02, o.plan_on = PlanOn::Mesh, o.min_margin = 1.0;
  const PlanProfile over = planProfile(PlanFor::Physics, barrett, o);
  EXPECT_EQ(over.closure_friction, 0.6);
  EXPECT_EQ(over.min_epsilon, 0.02);
  EXPECT_EQ(over.min_margin, 1.0);
  EXPECT_EQ(over.plan_on, PlanOn::Mesh);
  PlannerOptions po;
  applyPlanProfile(over, po);
  EXPECT_EQ(po.closure_friction, 0.6);
  EXPECT_EQ(po.min_epsilon, 0.02);
  EXPECT_EQ(po.min_margin, 1.0);
  EXPECT_EQ(parsePlanFor("physics"), PlanFor::Physics);
  EXPECT_EQ(parsePlanFor(toString(PlanFor::Geometry)), PlanFor::Geometry);
  EXPECT_FALSE(parsePlanFor("Physics").has_value());
}
}  // namespace eigengrasp
