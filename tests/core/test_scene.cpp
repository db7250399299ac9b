#include <gtest/gtest.h>

#include <thread>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/scene.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

namespace {

// Independent brute-force references, in double.
double segmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

double bruteTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a).normalized();
  const Vec3 q = p - n.dot(p - a) * n;  // projection onto the plane
  const double w0 = (b - q).cross(c - q).dot(n), w1 = (c - q).cross(a - q).dot(n), w2 = (a - q).cross(b - q).dot(n);
  if (w0 >= 0 && w1 >= 0 && w2 >= 0) return std::abs(n.dot(p - a));
  return std::min({segmentDistance(p, a, b), segmentDistance(p, b, c), segmentDistance(p, c, a)});
}

double bruteClosest(const Mesh& m, const Transform& T, const Vec3& p_world) {
  const Vec3 p = T.inverse() * p_world;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : m.faces())
    best = std::min(best, bruteTriangleDistance(p, m.vertices()[f[0]], m.vertices()[f[1]], m.vertices()[f[2]]));
  return best;
}

// Ray–triangle (Möller–Trumbore); returns t or +inf; `margin` is the smallest barycentric coordinate.
double bruteRayTriangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c, double& margin) {
  const Vec3 e1 = b - a, e2 = c - a, pv = d.cross(e2);
  const double det = e1.dot(pv);
  margin = -1;
  if (std::abs(det) < 1e-300) return std::numeric_limits<double>::infinity();
  const Vec3 tv = o - a;
  const double u = tv.dot(pv) / det;
  const Vec3 qv = tv.cross(e1);
  const double v = d.dot(qv) / det;
  const double t = e2.dot(qv) / det;
  margin = std::min({u, v, 1 - u - v});
  return (margin >= 0 && t > 0) ? t : std::numeric_limits<double>::infinity();
}

struct BruteHit {
  double t = std::numeric_limits<double>::infinity();
  double margin = 1.0;  // how far inside its triangle the hit is (0: on an edge)
};

BruteHit bruteRay(const Mesh& m, const Transform& T, const Vec3& o_world, const Vec3& d_world) {
  const Vec3 o = T.inverse() * o_world, d = T.linear().transpose() * d_world;
  BruteHit best;
  double closest_margin = 1.0;
  for (const auto& f : m.faces()) {
    double margin;
    const double t = bruteRayTriangle(o, d, m.vertices()[f[0]], m.vertices()[f[1]], m.vertices()[f[2]], margin);
    closest_margin = std::min(closest_margin, std::abs(margin));  // grazing an edge anywhere makes the case ambiguous
    if (t < best.t) {
      best.t = t;
      best.margin = margin;
    }
  }
  best.margin = std::min(best.margin, closest_margin);
  return best;
}

bool bruteSegmentCrosses(const Vec3& a, const Vec3& b, const Mesh& m, const Transform& T) {
  const Vec3 o = T.inverse() * a, d = T.inverse() * b - o;
  for (const auto& f : m.faces()) {
    double margin;
    const double t = bruteRayTriangle(o, d, m.vertices()[f[0]], m.vertices()[f[1]], m.vertices()[f[2]], margin);
    if (t <= 1.0) return true;
  }
  return false;
}

bool bruteInside(const Mesh& m, const Transform& T, const Vec3& p_world) {
  const Vec3 p = T.inverse() * p_world, d = Vec3(0.3, 0.5, 0.81).normalized();
  int crossings = 0;
  for (const auto& f : m.faces()) {
    double margin;
    if (std::isfinite(bruteRayTriangle(p, d, m.vertices()[f[0]], m.vertices()[f[1]], m.vertices()[f[2]], margin))) ++crossings;
  }
  return crossings % 2 == 1;
}

bool bruteCollide(const Mesh& a, const Transform& Ta, const Mesh& b, const Transform& Tb) {
  auto edges = [](const Mesh& from, const Transform& Tf, const Mesh& into, const Transform& Ti) {
    for (const auto& f : from.faces())
      for (int k = 0; k < 3; ++k)
        if (bruteSegmentCrosses(Tf * from.vertices()[f[k]], Tf * from.vertices()[f[(k + 1) % 3]], into, Ti)) return true;
    return false;
  };
  return edges(a, Ta, b, Tb) || edges(b, Tb, a, Ta) || bruteInside(b, Tb, Ta * a.vertices()[0]) ||
         bruteInside(a, Ta, Tb * b.vertices()[0]);
}

}  // namespace

TEST(Scene, closest_point_matches_brute_force_on_random_meshes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 6; ++trial) {
    Scene scene;
    const auto mesh = std::make_shared<const Mesh>(trial % 2 ? test::randomBlob(rng) : test::randomSoup(rng, 300));
    const Transform T = test::randomPose(rng, 0.5);
    const int body = scene.addBody(mesh, T);
    for (int i = 0; i < 200; ++i) {
      const Vec3 p(u(rng), u(rng), u(rng));
      const double expected = bruteClosest(*mesh, T, p);
      const ClosestPoint cp = scene.closestPoint(p, body);
      ASSERT_TRUE(cp.found);
      EXPECT_NEAR(cp.distance, expected, 1e-9 * expected + 1e-15);
      EXPECT_NEAR((cp.point - p).norm(), cp.distance, 1e-9 * expected + 1e-15);
      EXPECT_NEAR(cp.normal.norm(), 1.0, 1e-12);
      // A finite radius changes nothing when the answer lies within it, and finds nothing when it does not.
      const ClosestPoint bounded = scene.closestPoint(p, body, 1.01 * expected);
      ASSERT_TRUE(bounded.found);
      EXPECT_NEAR(bounded.distance, expected, 1e-9 * expected + 1e-15);
      EXPECT_FALSE(scene.closestPoint(p, body, 0.99 * expected).found);
    }
  }
}

TEST(Scene, closest_point_over_all_bodies_picks_the_nearest_body) {
  std::mt19937 rng(11);
  Scene scene;
  std::vector<std::shared_ptr<const Mesh>> meshes;
  std::vector<Transform> poses;
  for (int b = 0; b < 4; ++b) {
    meshes.push_back(std::make_shared<const Mesh>(test::randomBlob(rng, 0.3)));
    poses.push_back(test::randomPose(rng, 2.0));
    scene.addBody(meshes.back(), poses.back());
  }
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 100; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    double expected = std::numeric_limits<double>::infinity();
    for (int b = 0; b < 4; ++b) expected = std::min(expected, bruteClosest(*meshes[b], poses[b], p));
    EXPECT_NEAR(scene.closestPointAny(p).distance, expected, 1e-9 * expected);
  }
}

TEST(Scene, single_rays_and_packets_match_brute_force) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene scene;
  std::vector<std::shared_ptr<const Mesh>> meshes;
  std::vector<Transform> poses;
  for (int b = 0; b < 3; ++b) {
    meshes.push_back(std::make_shared<const Mesh>(b == 0 ? test::randomSoup(rng, 200) : test::randomBlob(rng, 0.4)));
    poses.push_back(test::randomPose(rng, 1.0));
    scene.addBody(meshes.back(), poses.back());
  }
  scene.commit();
  std::vector<Ray> rays;
  for (int i = 0; i < 1000; ++i) {
    Ray r;
    r.origin = Vec3(u(rng), u(rng), u(rng)) * 3.0;
    r.direction = (Vec3(u(rng), u(rng), u(rng)) * 0.8 - r.origin).normalized() * (0.5 + std::abs(u(rng)));
    rays.push_back(r);
  }
  std::vector<RayHit> packet(rays.size());
  scene.castRays(rays, packet);
  int hits = 0, compared = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    double expected = std::numeric_limits<double>::infinity();
    double margin = 1.0;
    int body = -1;
    for (int b = 0; b < 3; ++b) {
      const BruteHit h = bruteRay(*meshes[b], poses[b], rays[i].origin, rays[i].direction);
      margin = std::min(margin, h.margin < 0 ? 1.0 : h.margin);
      if (h.t < expected) {
        expected = h.t;
        body = b;
      }
    }
    if (margin < 1e-5) continue;  // grazes an edge: float and double may honestly disagree
    ++compared;
    const RayHit one = scene.castRay(rays[i]);
    ASSERT_EQ(one.hit, std::isfinite(expected)) << "ray " << i;
    ASSERT_EQ(packet[i].hit, one.hit) << "ray " << i;
    if (!one.hit) continue;
    ++hits;
    EXPECT_EQ(one.body, body);
    EXPECT_NEAR(one.t, expected, 1e-9 * expected);
    EXPECT_NEAR(packet[i].t, expected, 1e-9 * expected);
    EXPECT_LT((one.point - (rays[i].origin + expected * rays[i].direction)).norm(), 1e-9);
  }
  EXPECT_GT(compared, 900);
  EXPECT_GT(hits, 200);
}

TEST(Scene, segment_tests_match_brute_force) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  Scene scene;
  const auto mesh = std::make_shared<const Mesh>(test::randomBlob(rng, 0.8));
  const Transform T = test::randomPose(rng, 0.3);
  const int body = scene.addBody(mesh, T);
  int crossing = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    const bool expected = bruteSegmentCrosses(a, b, *mesh, T);
    EXPECT_EQ(scene.segmentHits(a, b, body), expected) << "segment " << i;
    crossing += expected;
  }
  EXPECT_GT(crossing, 100);
  EXPECT_LT(crossing, 450);
}

TEST(Scene, ray_on_one_body_ignores_the_others) {
  Scene scene;
  const int near = scene.addBody(std::make_shared<const Mesh>(makeBox(Vec3::Ones())), makeTransform(Vec3(0, 0, 0), Mat3::Identity()));
  const int far = scene.addBody(std::make_shared<const Mesh>(makeBox(Vec3::Ones())), makeTransform(Vec3(5, 0, 0), Mat3::Identity()));
  const Ray r{Vec3(-5, 0, 0), Vec3::UnitX(), 0.0, 100.0};
  EXPECT_NEAR(scene.castRay(r, near).t, 4.5, 1e-12);
  EXPECT_NEAR(scene.castRay(r, far).t, 9.5, 1e-12);
  EXPECT_THROW(scene.castRay(r), Error);  // the scene-wide query needs commit()
  scene.commit();
  EXPECT_EQ(scene.castRay(r).body, near);
  scene.setEnabled(near, false);
  scene.commit();
  EXPECT_EQ(scene.castRay(r).body, far);
}

TEST(Scene, collision_matches_brute_force_on_random_poses) {
  std::mt19937 rng(13);
  const auto a = std::make_shared<const Mesh>(test::randomBlob(rng, 0.5, 8, 12));
  const auto b = std::make_shared<const Mesh>(test::randomBlob(rng, 0.3, 8, 12));
  Scene scene;
  const int ia = scene.addBody(a);
  const int ib = scene.addBody(b);
  int colliding = 0, separate = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const Transform Ta = test::randomPose(rng, 0.3), Tb = test::randomPose(rng, 0.9);
    scene.setPose(ia, Ta);
    scene.setPose(ib, Tb);
    const bool expected = bruteCollide(*a, Ta, *b, Tb);
    const CollisionResult r = scene.collide(ia, ib);
    EXPECT_EQ(r.colliding, expected) << "trial " << trial;
    EXPECT_EQ(scene.collide(ib, ia).colliding, expected) << "trial " << trial;
    (expected ? colliding : separate)++;
  }
  EXPECT_GT(colliding, 20);
  EXPECT_GT(separate, 20);
}

TEST(Scene, containment_counts_as_collision_with_a_depth) {
  Scene scene;
  const int big = scene.addBody(std::make_shared<const Mesh>(makeBox(Vec3::Constant(2.0))));
  const int small = scene.addBody(std::make_shared<const Mesh>(makeBox(Vec3::Constant(0.2))));
  const CollisionResult inside = scene.collide(big, small);
  EXPECT_TRUE(inside.colliding);
  EXPECT_EQ(inside.crossing_edges, 0);
  EXPECT_NEAR(inside.penetration_depth, 0.9, 1e-9);  // a corner of the small box is 0.9 from the big box's faces
  scene.setPose(small, makeTransform(Vec3(0.95, 0, 0), Mat3::Identity()));
  const CollisionResult crossing = scene.collide(big, small);
  EXPECT_TRUE(crossing.colliding);
  EXPECT_GT(crossing.crossing_edges, 0);
  EXPECT_NEAR(crossing.penetration_depth, 0.15, 1e-9);  // the small box pokes 0.15 into the big one
  scene.setPose(small, makeTransform(Vec3(1.2, 0, 0), Mat3::Identity()));
  EXPECT_FALSE(scene.collide(big, small).colliding);
  EXPECT_TRUE(scene.contains(big, Vec3(0.5, 0.5, 0.5)));
  EXPECT_FALSE(scene.contains(big, Vec3(1.5, 0, 0)));
}

TEST(Scene, queries_are_thread_safe_once_committed) {
  std::mt19937 rng(17);
  Scene scene;
  const int body = scene.addBody(std::make_shared<const Mesh>(test::randomBlob(rng, 1.0, 30, 60)), test::randomPose(rng, 0.2));
  scene.commit();
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Vec3> points(4000);
  for (auto& p : points) p = Vec3(u(rng), u(rng), u(rng));
  std::vector<double> serial(points.size()), parallel(points.size());
  std::vector<double> serial_t(points.size()), parallel_t(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    serial[i] = scene.closestPoint(points[i], body).distance;
    serial_t[i] = scene.castRay({points[i] * 2.0, -points[i], 0.0, 10.0}).t;
  }
  auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      parallel[i] = scene.closestPoint(points[i], body).distance;
      parallel_t[i] = scene.castRay({points[i] * 2.0, -points[i], 0.0, 10.0}).t;
    }
  };
  std::thread t1(work, 0, points.size() / 2), t2(work, points.size() / 2, points.size());
  t1.join();
  t2.join();
  EXPECT_EQ(serial, parallel);
  EXPECT_EQ(serial_t, parallel_t);
}

TEST(Scene, rejects_empty_meshes_and_non_finite_input) {
  Scene scene;
  EXPECT_THROW(scene.addBody(std::make_shared<const Mesh>()), Error);
  const int b = scene.addBody(std::make_shared<const Mesh>(makeBox(Vec3::Ones())));
  EXPECT_THROW(scene.closestPoint(Vec3(std::nan(""), 0, 0), b), Error);
  Transform bad = Transform::Identity();
  bad.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(scene.setPose(b, bad), Error);
  EXPECT_THROW(scene.closestPoint(Vec3::Zero(), 5), Error);
}
