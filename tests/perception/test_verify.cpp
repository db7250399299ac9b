// The view check of registered poses (verify.hpp): a pose is confirmed only where the sensor saw the
// placed model's surface, refuted where it saw through it.
#include <gtest/gtest.h>

#include <cmath>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "eigengrasp/perception/verify.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
// A 20 × 6 × 4 cm box standing 0.8 m in front of a camera at the origin (z forward), before a wall at
// 1.2 m: the cloud a pinhole camera (320 × 240, f = 262 px) sees, and the box's true pose.
struct Shot {
  std::shared_ptr<const Mesh> box = std::make_shared<const Mesh>(makeBox(Vec3(0.06, 0.2, 0.04)));
  Transform T_camera_box = makeTransform(Vec3(0.02, -0.01, 0.8), rotationFromRpy(0.0, 0.3, 0.0));
  PointCloud cloud;
  Shot() {
    Scene scene;
    const int b = scene.addBody(box, T_camera_box, "box");
    auto wall = std::make_shared<const Mesh>(makeBox(Vec3(3.0, 3.0, 0.01)));
    const int w = scene.addBody(wall, makeTransform(Vec3(0, 0, 1.2), Mat3::Identity()), "wall");
    scene.commit();
    for (int v = 0; v < 240; ++v)
      for (int u = 0; u < 320; ++u) {
        const Vec3 d = Vec3((u - 160 + 0.5) / 262.0, (v - 120 + 0.5) / 262.0, 1.0).normalized();
        RayHit h = scene.castRay({Vec3::Zero(), d, 0.0, 10.0}, b);
        const RayHit hw = scene.castRay({Vec3::Zero(), d, 0.0, 10.0}, w);
        if (!h.hit || (hw.hit && hw.t < h.t)) h = hw;
        if (h.hit) cloud.points.push_back(h.t * d);
      }
  }
};
}  // namespace

TEST(PoseVerifier, the_true_pose_is_confirmed_and_poses_that_fill_seen_free_space_are_refuted) {
  const Shot s;
  const RangeImage view(s.cloud);
  const PoseVerifier mesh(s.box);
  const PoseCheck truth = mesh.check(view, s.T_camera_box);
  EXPECT_EQ(truth.status, PoseCheckStatus::Confirmed) << truth.reason;
  EXPECT_GT(truth.confidence, 0.97);
  EXPECT_GT(truth.supported, 500);
  // 3 cm towards the camera: the model floats in front of the surface the sensor saw.
  const PoseCheck nearer = mesh.check(view, makeTransform(Vec3(0, 0, -0.03), Mat3::Identity()) * s.T_camera_box);
  EXPECT_EQ(nearer.status, PoseCheckStatus::FreeSpaceViolation) << nearer.reason;
  EXPECT_LT(nearer.confidence, 0.1);
  // Turned 90° about the optical axis: its long side crosses where the sensor saw the wall.
  const PoseCheck turned = mesh.check(view, s.T_camera_box * makeTransform(Vec3::Zero(), rotationFromRpy(M_PI / 2, 0.0, 0.0)));
  EXPECT_EQ(turned.status, PoseCheckStatus::FreeSpaceViolation) << turned.reason;
  // 5 cm behind the seen surface: hidden by it, so nothing the view can confirm.
  const PoseCheck hidden = mesh.check(view, makeTransform(Vec3(0, 0, 0.05), Mat3::Identity()) * s.T_camera_box);
  EXPECT_EQ(hidden.status, PoseCheckStatus::Unsupported) << hidden.reason;
  EXPECT_EQ(hidden.violating, 0);
  EXPECT_GT(hidden.occluded, 500);
  // Out of the view altogether.
  const PoseCheck away = mesh.check(view, makeTransform(Vec3(0, 0, -5.0), Mat3::Identity()));
  EXPECT_EQ(away.status, PoseCheckStatus::NotInView) << away.reason;
  EXPECT_FALSE(away.ok());
}

TEST(PoseVerifier, a_point_model_is_splatted_its_hidden_side_counting_as_occluded) {
  // The box sampled all round: at the true pose its far side is nearer-observed (occluded), its near
  // side supported; 3 cm nearer, it is in seen free space.
  const Shot s;
  const RangeImage view(s.cloud);
  const PoseVerifier points(sampleSurface(*s.box, 0.004));
  const PoseCheck truth = points.check(view, s.T_camera_box);
  EXPECT_EQ(truth.status, PoseCheckStatus::Confirmed) << truth.reason;
  EXPECT_GT(truth.occluded, truth.supported / 2);  // the hidden half
  const PoseCheck nearer = points.check(view, makeTransform(Vec3(0, 0, -0.03), Mat3::Identity()) * s.T_camera_box);
  EXPECT_EQ(nearer.status, PoseCheckStatus::FreeSpaceViolation) << nearer.reason;
}

TEST(PoseVerifier, the_kinect_frames_milk_is_confirmed_and_a_flipped_milk_is_not) {
  // PCL's real Kinect frame: the milk carton where registration put it is what the sensor saw; the same
  // carton turned half round about its vertical axis and moved 4 cm sideways is not.
  const fs::path dir = test::datasets() / "scenes/kinect_milk";
  const PointCloud cloud = loadPointCloud(dir / "scan.pcd");
  const PointCloud model = loadPointCloud(dir / "models/milk.pcd");
  const TabletopResult seg = segmentTabletop(cloud);
  ASSERT_EQ(seg.status, TabletopResult::Status::Ok);
  const RangeImage view(cloud);
  const PoseVerifier verifier(model);
  bool confirmed = false;
  for (const auto& cluster : seg.clusters) {
    PointCloud part;
    for (int i : cluster) part.points.push_back(cloud.points[static_cast<std::size_t>(i)]);
    if (part.points.size() < 2000) continue;
    const RegistrationResult reg = registerModel(model, part);
    if (!reg.ok || reg.fitness < 0.9) continue;
    const PoseCheck c = verifier.check(view, reg.T_scene_model);
    EXPECT_EQ(c.status, PoseCheckStatus::Confirmed) << c.reason;
    Vec3 centre = Vec3::Zero();
    for (const Vec3& p : model.points) centre += p;
    centre /= static_cast<double>(model.points.size());
    // The table's normal in the model's frame is its up axis (the carton stands on the table).
    const Vec3 up = reg.T_scene_model.linear().transpose() * seg.plane.normal;
    const Transform flip = makeTransform(centre, Mat3::Identity()) * makeTransform(Vec3::Zero(), Eigen::AngleAxisd(M_PI, up).toRotationMatrix()) *
                           makeTransform(-centre, Mat3::Identity());
    const Transform wrong = makeTransform(Vec3(0.04, 0, 0), Mat3::Identity()) * reg.T_scene_model * flip;
    const PoseCheck w = verifier.check(view, wrong);
    EXPECT_FALSE(w.ok()) << w.reason;
    EXPECT_LT(w.confidence, c.confidence - 0.2);
    confirmed = true;
  }
  EXPECT_TRUE(confirmed) << "no cluster registered to the milk carton";
}

TEST(RangeImage, bad_input_is_refused) {
  EXPECT_THROW(RangeImage(PointCloud{}), Error);
  PointCloud one;
  one.points.push_back(Vec3(0, 0, 1));
  EXPECT_THROW(RangeImage(one, 0.0), Error);
  EXPECT_THROW(RangeImage(one, 1.0), Error);
  const RangeImage view(one);
  EXPECT_NEAR(view.range(Vec3(0, 0, 1)), 1.0, 1e-6);
  EXPECT_TRUE(std::isnan(view.range(Vec3(0.5, 0, 1))));
  EXPECT_THROW(PoseVerifier(std::shared_ptr<const Mesh>()), Error);
  EXPECT_THROW(PoseVerifier(PointCloud{}), Error);
}

TEST(RegisterOnPlane, an_upright_box_seen_from_above_is_aligned_by_its_footprint) {
  // A 10 × 5 × 3 cm box standing on the plane z = 0, turned 0.7 rad, seen only from above and one side
  // (the points whose faces look at a viewpoint up and to the side): features find little on its flat
  // faces; the footprint's axis and ICP find it, up to its half-turn symmetry.
  const Mesh box = makeBox(Vec3(0.10, 0.05, 0.03)).transformed(makeTransform(Vec3(0, 0, 0.015), Mat3::Identity()));
  const PointCloud model = sampleSurface(box, 0.003);
  const Transform truth = makeTransform(Vec3(0.3, -0.1, 0.0), Eigen::AngleAxisd(0.7, Vec3::UnitZ()).toRotationMatrix());
  const Vec3 eye(0.0, -0.6, 0.5);
  PointCloud scene;
  const PointCloud dense = sampleSurface(box, 0.002, 7);
  for (const Vec3& p : dense.points) {
    const Vec3 q = truth * p;
    // The box's outward normal at p: the face it lies on (axis of the largest relative coordinate).
    const Vec3 rel = (p - Vec3(0, 0, 0.015)).cwiseQuotient(Vec3(0.05, 0.025, 0.015));
    Eigen::Index k;
    rel.cwiseAbs().maxCoeff(&k);
    Vec3 n = Vec3::Zero();
    n[k] = rel[k] > 0 ? 1.0 : -1.0;
    if ((truth.linear() * n).dot(eye - q) > 0.0) scene.points.push_back(q);
  }
  Plane table;
  table.normal = Vec3::UnitZ();
  table.d = 0.0;
  const std::vector<RegistrationCandidate> c = registerOnPlane(model, scene, table);
  ASSERT_FALSE(c.empty());
  const Transform& T = c.front().T_scene_model;
  EXPECT_GT(c.front().fitness, 0.9);
  EXPECT_LT((T * Vec3(0, 0, 0.015) - truth * Vec3(0, 0, 0.015)).norm(), 0.003);
  // The long axis where the truth's is, either way round; up stays up.
  EXPECT_GT(std::abs((T.linear() * Vec3::UnitX()).dot(truth.linear() * Vec3::UnitX())), std::cos(3.0 * M_PI / 180.0));
  EXPECT_GT((T.linear() * Vec3::UnitZ()).z(), std::cos(3.0 * M_PI / 180.0));
  EXPECT_THROW(registerOnPlane(PointCloud{}, scene, table), Error);
}

TEST(RestingPoses, a_box_rests_on_its_six_faces_by_their_areas_and_is_found_lying_on_its_side) {
  // A 10 × 5 × 3 cm box: six resting faces, each face's share of the area (the two 10 × 5 faces 26 %,
  // the 10 × 3 ones 16 %, the 5 × 3 ones 8 %), each rotation turning that face's normal down.
  const Mesh box = makeBox(Vec3(0.10, 0.05, 0.03)).transformed(makeTransform(Vec3(0, 0, 0.015), Mat3::Identity()));
  const std::vector<RestingPose> rests = restingPoses(box);
  ASSERT_EQ(rests.size(), 6u);
  double total = 0.0;
  int sides = 0;  // the rests that turn a 10 × 3 face (normal ±y) down
  const RestingPose* side = nullptr;
  for (const RestingPose& r : rests) {
    total += r.share;
    EXPECT_NEAR((r.rotation.transpose() * r.rotation - Mat3::Identity()).norm(), 0.0, 1e-9);
    const Vec3 down = r.rotation.transpose() * -Vec3::UnitZ();  // the face's normal, in the box's frame
    const double area = std::abs(down.x()) > 0.99 ? 0.05 * 0.03 : std::abs(down.y()) > 0.99 ? 0.10 * 0.03 : 0.10 * 0.05;
    EXPECT_NEAR(r.share, area / (2 * (0.05 * 0.03 + 0.10 * 0.03 + 0.10 * 0.05)), 1e-6);
    if (std::abs(down.y()) > 0.99) ++sides, side = &r;
  }
  EXPECT_NEAR(total, 1.0, 1e-9);
  ASSERT_EQ(sides, 2);
  // The box lying on a 10 × 3 face, turned 0.4 rad, seen from above and one side: registerOnPlane finds
  // it with that rest, up to the box's symmetry (two guesses refined of its eight).
  const PointCloud model = sampleSurface(box, 0.003);
  const Mat3 lie = side->rotation;
  double low = 1e9;
  for (const Vec3& v : box.vertices()) low = std::min(low, (lie * v).z());
  const Transform truth = makeTransform(Vec3(0.3, -0.1, -low), Eigen::AngleAxisd(0.4, Vec3::UnitZ()).toRotationMatrix() * lie);
  const Vec3 eye(0.0, -0.6, 0.5);
  PointCloud scene;
  for (const Vec3& p : sampleSurface(box, 0.002, 7).points) {
    const Vec3 rel = (p - Vec3(0, 0, 0.015)).cwiseQuotient(Vec3(0.05, 0.025, 0.015));
    Eigen::Index k;
    rel.cwiseAbs().maxCoeff(&k);
    Vec3 n = Vec3::Zero();
    n[k] = rel[k] > 0 ? 1.0 : -1.0;
    if ((truth.linear() * n).dot(eye - truth * p) > 0.0 && (truth.linear() * n).z() > -0.5) scene.points.push_back(truth * p);
  }
  Plane table;
  table.normal = Vec3::UnitZ();
  table.d = 0.0;
  const RegistrationModel prepared(model);
  const std::vector<RegistrationCandidate> c = registerOnPlane(prepared, scene, table, {}, lie, 2);
  ASSERT_FALSE(c.empty());
  const Transform& T = c.front().T_scene_model;
  EXPECT_GT(c.front().fitness, 0.9);
  EXPECT_LT((T * Vec3(0, 0, 0.015) - truth * Vec3(0, 0, 0.015)).norm(), 0.003);
  for (int i = 0; i < 3; ++i)  // each axis where the truth's is, either way round
    EXPECT_GT(std::abs(T.linear().col(i).dot(truth.linear().col(i))), std::cos(3.0 * M_PI / 180.0)) << "axis " << i;
  EXPECT_THROW(restingPoses(Mesh{}), Error);
}

TEST(MeasurePose, a_pose_is_measured_where_it_stands_and_refinePose_moves_it) {
  // A box's visible side, and the box model: measured at the truth, the fit is whole and the pose the
  // same; measured 4 mm off, the pose stays off (no ICP step) and fits less; refined from there, ICP
  // brings it back.
  const Mesh box = makeBox(Vec3(0.1, 0.05, 0.03));
  const PointCloud model = sampleSurface(box, 0.003);
  PointCloud scene;
  for (const Vec3& p : model.points)
    if (p.z() > 0.014) scene.points.push_back(p);  // the top face
  const RegistrationModel rm(model);
  const RegistrationCandidate at = measurePose(rm, scene, Transform::Identity());
  EXPECT_GT(at.fitness, 0.99);
  EXPECT_LT(at.T_scene_model.translation().norm(), 1e-6);
  const Transform off = makeTransform(Vec3(0.0, 0.0, 0.004), Mat3::Identity());
  const RegistrationCandidate shifted = measurePose(rm, scene, off);
  EXPECT_LT((shifted.T_scene_model.translation() - off.translation()).norm(), 1e-6);
  EXPECT_LT(shifted.inlier_rmse, 0.005);
  EXPECT_GT(shifted.inlier_rmse, at.inlier_rmse + 0.002);
  const RegistrationCandidate refined = refinePose(rm, scene, off);
  EXPECT_LT(std::abs(refined.T_scene_model.translation().z()), 0.001);
  EXPECT_THROW(measurePose(rm, PointCloud{}, off), Error);
}
