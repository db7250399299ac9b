#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
fs::path pclTest() { return test::sharedData() / "pcl/test"; }
// PCL's Kinect frame and milk model, shipped in datasets/ (the same bytes as pcl/test's).
fs::path kinectMilk() { return test::datasets() / "scenes/kinect_milk"; }

Vec3 centroid(const PointCloud& c, const std::vector<int>& idx) {
  Vec3 s = Vec3::Zero();
  for (int i : idx) s += c.points[static_cast<std::size_t>(i)];
  return s / static_cast<double>(idx.size());
}

PointCloud subset(const PointCloud& c, const std::vector<int>& idx) {
  PointCloud out;
  for (int i : idx) out.points.push_back(c.points[static_cast<std::size_t>(i)]);
  return out;
}

double angleDeg(const Mat3& a, const Mat3& b) { return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI; }
}  // namespace

TEST(PointCloud, loads_pcd_drops_nan_and_reports_bad_files) {
  const PointCloud milk = loadPointCloud(kinectMilk() / "models/milk.pcd");
  EXPECT_EQ(milk.points.size(), 13704u);
  EXPECT_TRUE(milk.labels.empty());
  const PointCloud scene = loadPointCloud(kinectMilk() / "scan.pcd");  // 640×480, NaN where no depth
  EXPECT_LT(scene.points.size(), 307200u);
  EXPECT_GT(scene.points.size(), 100000u);
  for (const auto& p : scene.points) ASSERT_TRUE(p.allFinite());
  const fs::path dir = test::tempDir("clouds");
  test::writeFile(dir / "nan.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\nnan 1 2\n");
  try {
    loadPointCloud(dir / "nan.pcd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no finite point"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadPointCloud(dir / "none.pcd"), Error);
  test::writeFile(dir / "junk.pcd", "this is not a point cloud\n");
  EXPECT_THROW(loadPointCloud(dir / "junk.pcd"), Error);
  EXPECT_THROW(segmentTabletop(PointCloud{}), Error);
}

TEST(PointCloud, voxel_downsampling_keeps_one_input_point_per_voxel) {
  const PointCloud milk = loadPointCloud(kinectMilk() / "models/milk.pcd");
  const double leaf = 0.01;
  const std::vector<int> idx = voxelDownsample(milk, leaf);
  std::set<std::tuple<long, long, long>> cells;
  for (int i : idx) {
    const Vec3& p = milk.points[static_cast<std::size_t>(i)];
    EXPECT_TRUE(cells.insert({std::lround(std::floor(p.x() / leaf)), std::lround(std::floor(p.y() / leaf)), std::lround(std::floor(p.z() / leaf))}).second);
  }
  // Every input point has a kept point within a voxel diagonal.
  for (std::size_t k = 0; k < milk.points.size(); k += 97) {
    double best = 1e9;
    for (int i : idx) best = std::min(best, (milk.points[k] - milk.points[static_cast<std::size_t>(i)]).norm());
    EXPECT_LT(best, std::sqrt(3.0) * leaf);
  }
  EXPECT_LT(idx.size(), milk.points.size() / 5);
}

TEST(Tabletop, milk_model_is_recovered_from_the_kinect_scene_under_known_transforms) {
  // The milk model sits exactly on the milk/Clorox scene (its ground-truth pose is the identity). Moving
  // the model by T and registering it to the scene's milk cluster must give T⁻¹.
  const PointCloud scene = loadPointCloud(kinectMilk() / "scan.pcd");
  const PointCloud milk = loadPointCloud(kinectMilk() / "models/milk.pcd");
  const TabletopResult seg = segmentTabletop(scene);
  ASSERT_EQ(seg.status, TabletopResult::Status::Ok) << seg.reason;
  ASSERT_GE(seg.clusters.size(), 2u);
  const Vec3 milk_centre = centroid(milk, voxelDownsample(milk, 0.005));
  std::size_t best = 0;
  for (std::size_t k = 1; k < seg.clusters.size(); ++k)
    if ((centroid(scene, seg.clusters[k]) - milk_centre).norm() < (centroid(scene, seg.clusters[best]) - milk_centre).norm()) best = k;
  ASSERT_LT((centroid(scene, seg.clusters[best]) - milk_centre).norm(), 0.03);
  const PointCloud cluster = subset(scene, seg.clusters[best]);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    Transform T = test::randomPose(rng, 0.2);
    PointCloud moved;
    for (const auto& p : milk.points) moved.points.push_back(T * p);
    const RegistrationResult r = registerModel(moved, cluster);
    ASSERT_TRUE(r.ok) << r.reason;
    const Transform truth = T.inverse(Eigen::Isometry);
    const Vec3 c = T * milk_centre;  // compare where the model is, not at an arbitrary origin
    EXPECT_LT((r.T_scene_model * c - truth * c).norm(), 0.005) << "trial " << trial;
    EXPECT_LT(angleDeg(r.T_scene_model.linear(), truth.linear()), 3.0) << "trial " << trial;
    EXPECT_GT(r.fitness, 0.8);
    EXPECT_LT(r.inlier_rmse, 0.004);
  }
  // The caller's plausibility test sees every coarse pose before its fine ICP: one that refuses them all
  // leaves no candidate, with the reason; one that passes them all changes nothing.
  RegistrationOptions o;
  int asked = 0;
  o.plausible = [&asked](const Transform& T) { return ++asked, !T.matrix().allFinite(); };
  const RegistrationResult refused = registerModel(milk, cluster, o);
  EXPECT_GT(asked, 0);
  EXPECT_FALSE(refused.ok);
  EXPECT_TRUE(refused.candidates.empty());
  EXPECT_NE(refused.reason.find("fills space the view saw through"), std::string::npos) << refused.reason;
  o.plausible = [](const Transform&) { return true; };
  const RegistrationResult passed = registerModel(milk, cluster, o), plain = registerModel(milk, cluster);
  ASSERT_TRUE(passed.ok) << passed.reason;
  EXPECT_TRUE(passed.T_scene_model.isApprox(plain.T_scene_model));
  EXPECT_EQ(passed.fitness, plain.fitness);
  // A model that is not there is rejected with a reason.
  const PointCloud can = sampleSurface(makeCylinder(0.1, 0.02, 48, 2), 0.004);
  const RegistrationResult wrong = registerModel(can, cluster);
  EXPECT_FALSE(wrong.ok);
  EXPECT_NE(wrong.reason.find("poor fit"), std::string::npos) << wrong.reason;
}

namespace {
// Clusters matched to labelled objects: a pair matches when their intersection over union on the
// downsampled points is ≥ 0.5 (which makes a match unique). `object_of` maps a label to an object, or −1.
struct Match {
  int clusters_matched = 0, objects_matched = 0, objects = 0;
};
Match matchClusters(const PointCloud& cloud, const TabletopResult& seg, const std::function<int(int)>& object_of) {
  std::map<int, std::set<int>> objects;  // object → downsampled indices
  for (int i : seg.sample)
    if (const int o = object_of(cloud.labels[static_cast<std::size_t>(i)]); o >= 0) objects[o].insert(i);
  Match m;
  m.objects = static_cast<int>(objects.size());
  std::set<int> matched;
  for (const auto& c : seg.clusters)
    for (const auto& [obj, pts] : objects) {
      std::size_t inter = 0;
      for (int i : c) inter += pts.count(i);
      if (static_cast<double>(inter) / static_cast<double>(c.size() + pts.size() - inter) >= 0.5) {
        ++m.clusters_matched;
        matched.insert(obj);
        break;
      }
    }
  m.objects_matched = static_cast<int>(matched.size());
  return m;
}
int byBody(int label) { return label > 0 ? label : -1; }        // rendered scans: the body hit, 0 the table
int byOsdLabel(int label) { return label >= 20 ? label / 10 : -1; }  // mOSD: 20–29 object 1, 30–39 object 2, …
}  // namespace

TEST(Tabletop, labelled_osd_scenes_are_segmented_with_high_precision_and_recall) {
  // mOSD: per-point labels, 0 NaN, 1–9 table, 20–29 object 1, 30–39 object 2, … A cluster and an object
  // match when their intersection over union (on the downsampled points) is at least 0.5.
  EIGENGRASP_REQUIRE_SHARED("pcl-data/segmentation/mOSD");
  const fs::path dir = test::sharedData() / "pcl-data/segmentation/mOSD";
  // The simple scenes (boxes standing apart, cylinders apart, cylinders side by side) must reach 0.9; the
  // others (stacked, occluded, mixed) are reported in docs/PERFORMANCE.md. Plain Euclidean clustering
  // fails two of these three (learn33: a bowl split by a gap in the depth; test31: touching cylinders).
  for (const char* scene_name : {"test/test0.pcd", "learn/learn33.pcd", "test/test31.pcd"}) {
    const PointCloud cloud = loadPointCloud(dir / scene_name);
    ASSERT_EQ(cloud.labels.size(), cloud.points.size());
    const TabletopResult seg = segmentTabletop(cloud);
    ASSERT_EQ(seg.status, TabletopResult::Status::Ok) << scene_name << ": " << seg.reason;
    const Match m = matchClusters(cloud, seg, byOsdLabel);
    const double precision = static_cast<double>(m.clusters_matched) / static_cast<double>(seg.clusters.size());
    const double recall = static_cast<double>(m.objects_matched) / static_cast<double>(m.objects);
    EXPECT_GE(precision, 0.9) << scene_name << ": " << seg.clusters.size() << " clusters, " << m.objects << " objects";
    EXPECT_GE(recall, 0.9) << scene_name << ": " << seg.clusters.size() << " clusters, " << m.objects << " objects";
  }
}

namespace {
// The table's frame seen by a camera at the origin looking along +z: a table 0.8 m ahead, tilted 50°
// about x so the camera sees the objects' sides, not only their tops (its top the plane z = 0.8, up −z).
Transform tableFrame() {
  return Transform(Eigen::Translation3d(0, 0, 0.8)) * Eigen::AngleAxisd(-0.87, Vec3::UnitX()) * Transform(Eigen::Translation3d(0, 0, -0.8));
}
// A 1 m table in that frame, ready for objects.
Scene tableScene() {
  Scene scene;
  scene.addBody(std::make_shared<const Mesh>(makeBox(Vec3(1.0, 1.0, 0.02))), tableFrame() * makeTransform(Vec3(0, 0, 0.81), Mat3::Identity()), "table");
  return scene;
}
// A 320×240 depth camera (f = 300 px) at the origin, rendered with the Embree scene, with 1 mm Gaussian
// depth noise; each point labelled with the body it hit.
PointCloud depthScan(const Scene& scene, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.001);
  PointCloud cloud;
  const double f = 300.0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      const Vec3 dir = Vec3((x - 159.5) / f, (y - 119.5) / f, 1.0).normalized();
      const RayHit h = scene.castRay({Vec3::Zero(), dir, 0.0, 3.0});
      if (!h.hit) continue;
      cloud.points.push_back(h.point + noise(rng) * dir);
      cloud.labels.push_back(h.body);
    }
  return cloud;
}
// Boxes and cylinders standing on the table; labels: 0 table, k the k-th object (1-based).
struct Placed {
  Mesh mesh;
  Vec3 at;  // its centre in the table's frame
};
PointCloud renderTabletop(const std::vector<Placed>& objects, unsigned seed) {
  std::mt19937 rng(seed);
  Scene scene = tableScene();
  for (const auto& o : objects) scene.addBody(std::make_shared<const Mesh>(o.mesh), tableFrame() * makeTransform(o.at, Mat3::Identity()), "object");
  scene.commit();
  return depthScan(scene, rng);
}
}  // namespace

TEST(Tabletop, touching_and_stacked_objects_are_split_at_concave_creases) {
  // A short can touching a tall one behind it, a box standing against a can, a box stacked on a bigger
  // box: the objects touch, so Euclidean clustering joins each pair; the crease between them is concave
  // (or the near one passes in front of the far one), so the default segmentation keeps them apart.
  // Not split (limits): two cans of the same height (their tops make one flat surface), and two cans side
  // by side seen across their contact, where the normals graze the view and their side is a guess.
  const double h = 0.1;
  const std::vector<std::vector<Placed>> scenes = {
      {{makeCylinder(0.035, h, 48), Vec3(0.0, 0.035, 0.8 - h / 2)}, {makeCylinder(0.03, 2 * h, 48), Vec3(0.0, -0.03, 0.8 - h)}},
      {{makeBox(Vec3(0.08, 0.06, h)), Vec3(-0.04, 0.0, 0.8 - h / 2)}, {makeCylinder(0.03, 0.14, 48), Vec3(0.03, 0.0, 0.8 - 0.07)}},
      {{makeBox(Vec3(0.16, 0.12, 0.06)), Vec3(0, 0, 0.8 - 0.03)}, {makeBox(Vec3(0.08, 0.06, 0.05)), Vec3(0.01, 0.0, 0.8 - 0.06 - 0.025)}},
  };
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    const PointCloud cloud = renderTabletop(scenes[k], static_cast<unsigned>(k + 1));
    const TabletopResult seg = segmentTabletop(cloud);
    ASSERT_EQ(seg.status, TabletopResult::Status::Ok) << seg.reason;
    EXPECT_EQ(seg.clusters.size(), 2u) << "scene " << k;
    EXPECT_EQ(matchClusters(cloud, seg, byBody).objects_matched, 2) << "scene " << k;
    TabletopOptions euclidean;
    euclidean.concave_tolerance = M_PI;
    const TabletopResult joined = segmentTabletop(cloud, euclidean);
    EXPECT_EQ(joined.clusters.size(), 1u) << "scene " << k;  // the pair touches: the crease test is what splits it
  }
  // One box alone stays whole: its faces meet at convex edges.
  const PointCloud box = renderTabletop({{makeBox(Vec3(0.12, 0.08, 0.1)), Vec3(0, 0, 0.75)}}, 9);
  const TabletopResult one = segmentTabletop(box);
  EXPECT_EQ(one.clusters.size(), 1u);
  EXPECT_EQ(matchClusters(box, one, byBody).objects_matched, 1);
}

TEST(Tabletop, a_flat_object_keeps_its_points_below_the_object_height) {
  // A plate 8 mm thick lies flat (under the 1 cm object height) with a block on it that rises to 16 mm
  // (a wrench's head), beside a tall box. The hysteresis takes the plate into the block's cluster, not
  // the table's points; the tall box keeps its cut at min_height (the table's points by its foot would
  // pull its fit down). Labels: 1 the plate, 2 the block, 3 the tall box.
  const PointCloud cloud = renderTabletop({{makeBox(Vec3(0.18, 0.06, 0.008)), Vec3(-0.05, 0.0, 0.8 - 0.004)},
                                           {makeBox(Vec3(0.04, 0.04, 0.008)), Vec3(-0.1, 0.0, 0.8 - 0.012)},
                                           {makeBox(Vec3(0.08, 0.06, 0.1)), Vec3(0.15, 0.0, 0.75)}},
                                          5);
  auto segment = [&](double grow_height) {
    TabletopOptions o;
    o.grow_height = grow_height;
    return segmentTabletop(cloud, o);
  };
  const TabletopResult seg = segment(TabletopOptions{}.grow_height);
  int plate_points = 0;  // the plate's points in the downsampled cloud
  for (int i : seg.sample) plate_points += cloud.labels[static_cast<std::size_t>(i)] == 1;
  ASSERT_GT(plate_points, 200);
  // The plate's and the table's points in the cluster that holds the block.
  auto withBlock = [&](const TabletopResult& r, int& plate, int& table) {
    plate = table = 0;
    for (const auto& c : r.clusters) {
      int count[4] = {0, 0, 0, 0};
      for (int i : c) ++count[std::clamp(cloud.labels[static_cast<std::size_t>(i)], 0, 3)];
      if (count[2] > 0) plate = count[1], table = count[0];
    }
  };
  int plate = 0, table = 0;
  withBlock(seg, plate, table);
  EXPECT_GE(plate, 0.85 * plate_points) << plate_points;  // its rim, where the median meets the table, is lost
  EXPECT_LE(table, 0.03 * plate) << "table points taken in";
  int cut_plate = 0, cut_table = 0;
  withBlock(segment(0.0), cut_plate, cut_table);
  EXPECT_LT(cut_plate, 0.2 * plate_points) << "without the hysteresis the plate is cut away";
  bool tall_seen = false;
  for (const auto& c : seg.clusters) {
    if (cloud.labels[static_cast<std::size_t>(c.front())] != 3) continue;
    tall_seen = true;
    for (int i : c) EXPECT_GT(seg.plane.signedDistance(cloud.points[static_cast<std::size_t>(i)]), TabletopOptions{}.min_height);
  }
  EXPECT_TRUE(tall_seen);
  TabletopOptions bad;
  bad.grow_height = bad.min_height;
  EXPECT_THROW(segmentTabletop(cloud, bad), Error);
}

TEST(Tabletop, mug_stereo_and_lms400_scans_give_a_plane_and_objects) {
  EIGENGRASP_REQUIRE_SHARED("pcl/test/table_scene_mug_stereo_textured.pcd");
  EIGENGRASP_REQUIRE_SHARED("pcl-learning/data/table_scene_lms400_downsampled.pcd");
  for (const fs::path& p : {pclTest() / "table_scene_mug_stereo_textured.pcd", test::sharedData() / "pcl-learning/data/table_scene_lms400_downsampled.pcd"}) {
    const TabletopResult seg = segmentTabletop(loadPointCloud(p));
    EXPECT_EQ(seg.status, TabletopResult::Status::Ok) << p << ": " << seg.reason;
    EXPECT_GE(seg.clusters.size(), 1u) << p;
    EXPECT_NEAR(seg.plane.normal.norm(), 1.0, 1e-9);
  }
}

TEST(Tabletop, synthetic_scans_of_ycb_objects_are_segmented_and_registered) {
  // A depth camera rendered with the Embree scene: a table and the YCB soup can at random poses on it,
  // with Gaussian depth noise; the can's model is a cloud sampled from its mesh.
  const auto can = std::make_shared<const Mesh>(loadMesh(test::datasets() / "objects/soup_can/mesh.obj").mesh);
  const PointCloud model = sampleSurface(*can, 0.003);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Transform W = tableFrame();
  for (int trial = 0; trial < 3; ++trial) {
    Scene scene = tableScene();
    const Bounds b = can->bounds();
    // Upright on the table (its axis along −z towards the camera), turned about its axis at random.
    const Mat3 R = Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix() * Eigen::AngleAxisd(M_PI * u(rng), Vec3::UnitZ()).toRotationMatrix();
    const Vec3 base_centre((b.min + b.max).x() / 2, (b.min + b.max).y() / 2, b.min.z());
    const Transform T_world_can = W * makeTransform(Vec3(0.1 * u(rng), 0.1 * u(rng), 0.8), R) * Transform(Eigen::Translation3d(-base_centre));
    scene.addBody(can, T_world_can, "can");
    scene.commit();
    const PointCloud cloud = depthScan(scene, rng);
    const TabletopResult seg = segmentTabletop(cloud);
    ASSERT_EQ(seg.status, TabletopResult::Status::Ok) << seg.reason;
    ASSERT_EQ(seg.clusters.size(), 1u) << "trial " << trial;
    EXPECT_GT(seg.plane.normal.dot(W.linear() * -Vec3::UnitZ()), 0.99);  // the table's up
    const RegistrationResult r = registerModel(model, subset(cloud, seg.clusters[0]));
    ASSERT_TRUE(r.ok) << r.reason;
    // A can is symmetric about its axis (its label is not in the geometry), so the turn about the axis is
    // not observable: compare where its centre and its axis go.
    const Vec3 c = 0.5 * (b.min + b.max);
    EXPECT_LT((r.T_scene_model * c - T_world_can * c).norm(), 0.005) << "trial " << trial;
    const Vec3 axis = r.T_scene_model.linear() * Vec3::UnitZ(), true_axis = T_world_can.linear() * Vec3::UnitZ();
    EXPECT_LT(std::acos(std::min(1.0, std::abs(axis.dot(true_axis)))) * 180.0 / M_PI, 3.0) << "trial " << trial;
  }
}

TEST(PointCloud, a_written_pcd_reads_back_with_its_points_and_viewpoint) {
  PointCloud c;
  c.points = {Vec3(0.1, 0.2, 0.9), Vec3(-0.3, 0.0, 1.2), Vec3(0.0, 0.05, 0.7)};
  c.viewpoint = Vec3(0.5, -0.25, 0.125);
  const fs::path file = test::tempDir("pcd") / "c.pcd";
  savePointCloudPcd(c, file);
  const PointCloud back = loadPointCloud(file);
  ASSERT_EQ(back.points.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_LT((back.points[i] - c.points[i]).norm(), 1e-6);
  EXPECT_LT((back.viewpoint - c.viewpoint).norm(), 1e-6);
  // The Kinect frames carry the origin.
  EXPECT_EQ(loadPointCloud(kinectMilk() / "scan.pcd").viewpoint, Vec3::Zero());
}

TEST(ConvexHull, a_cluster_becomes_a_closed_mesh) {
  const PointCloud milk = loadPointCloud(kinectMilk() / "models/milk.pcd");
  const Mesh hull = convexHullMesh(milk.points);
  EXPECT_TRUE(hull.closed());
  EXPECT_GT(hull.volume(), 0.0);  // outward normals
  for (std::size_t k = 0; k < milk.points.size(); k += 101) {
    // every point inside or on the hull: behind every face plane
    for (std::size_t f = 0; f < hull.faces().size(); f += 7)
      EXPECT_LE(hull.faceNormals()[f].dot(milk.points[k] - hull.vertices()[hull.faces()[f][0]]), 1e-9);
  }
  EXPECT_THROW(convexHullMesh({Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3(1, 1, 0)}), Error);  // flat
}

TEST(Tabletop, a_scene_without_a_table_or_without_objects_is_a_status_with_its_reason) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.2);
  PointCloud blob;  // a Gaussian blob: no plane holds 5 % of it
  for (int i = 0; i < 20000; ++i) blob.points.emplace_back(n(rng), n(rng), 1.0 + n(rng));
  const TabletopResult a = segmentTabletop(blob);
  EXPECT_EQ(a.status, TabletopResult::Status::NoPlane);
  EXPECT_NE(a.reason.find("no plane"), std::string::npos) << a.reason;
  PointCloud table;  // a bare table
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (int i = 0; i < 20000; ++i) table.points.emplace_back(u(rng), u(rng), 0.9);
  const TabletopResult b = segmentTabletop(table);
  EXPECT_EQ(b.status, TabletopResult::Status::NoObjects);
  EXPECT_FALSE(b.reason.empty());
  EXPECT_NEAR(std::abs(b.plane.normal.z()), 1.0, 1e-6);
  TabletopOptions bad;
  bad.voxel = 0.0;
  EXPECT_THROW(segmentTabletop(table, bad), Error);
  for (double tol : {0.0, -0.1, 4.0, std::nan("")}) {
    TabletopOptions b2;
    b2.concave_tolerance = tol;
    EXPECT_THROW(segmentTabletop(table, b2), Error) << tol;
  }
  TabletopOptions b3;
  b3.support_gap = -0.01;
  EXPECT_THROW(segmentTabletop(table, b3), Error);
}
