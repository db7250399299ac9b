#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <set>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/mesh_simplify.hpp"
#include "eigengrasp/core/scene.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

TEST(Mesh, box_has_analytic_volume_area_centre_and_radius) {
  const Mesh box = makeBox(Vec3(2.0, 4.0, 6.0));
  EXPECT_NEAR(box.volume(), 48.0, 1e-12);
  EXPECT_NEAR(box.area(), 2 * (8.0 + 12.0 + 24.0), 1e-12);
  EXPECT_LT(box.centerOfMass().norm(), 1e-12);
  EXPECT_NEAR(box.maxRadius(), std::sqrt(1.0 + 4.0 + 9.0), 1e-12);
  EXPECT_TRUE(box.closed());
  EXPECT_EQ(box.faceNormals().size(), 12u);
  for (std::size_t i = 0; i < box.numFaces(); ++i) {
    const auto& f = box.faces()[i];
    const Vec3 centroid = (box.vertices()[f[0]] + box.vertices()[f[1]] + box.vertices()[f[2]]) / 3.0;
    EXPECT_GT(box.faceNormals()[i].dot(centroid), 0.0) << "face " << i << " normal points inward";
  }
}

TEST(Mesh, centre_of_mass_follows_a_rigid_motion_and_volume_does_not_change) {
  std::mt19937 rng(3);
  const Mesh blob = test::randomBlob(rng);
  const Transform T = test::randomPose(rng, 2.0);
  const Mesh moved = blob.transformed(T);
  EXPECT_NEAR(moved.volume(), blob.volume(), 1e-12 * std::abs(blob.volume()) + 1e-14);
  EXPECT_LT((moved.centerOfMass() - T * blob.centerOfMass()).norm(), 1e-12);
  EXPECT_NEAR(moved.maxRadius(), blob.maxRadius(), 1e-12);
}

TEST(Mesh, primitives_approach_their_analytic_volumes) {
  const double r = 0.03, l = 0.08;
  EXPECT_NEAR(makeSphere(r, 48, 96).volume(), 4.0 / 3.0 * std::numbers::pi * r * r * r, 0.01 * r * r * r);
  EXPECT_NEAR(makeCylinder(r, l, 128).volume(), std::numbers::pi * r * r * l, 0.002 * r * r * l);
  const double capsule = std::numbers::pi * r * r * l + 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(makeCapsule(r, l, 128, 32).volume(), capsule, 0.005 * capsule);
  const double cone = std::numbers::pi * r * r * l / 3.0;
  const Mesh c = makeCone(r, l, 128, 8);
  EXPECT_NEAR(c.volume(), cone, 0.002 * cone);
  EXPECT_NEAR(c.centerOfMass().z(), -l / 4.0, 1e-3 * l);  // a quarter of the height above the base
  for (const Mesh& m : {makeSphere(r), makeCylinder(r, l), makeCapsule(r, l), makeEllipsoid(Vec3(1, 2, 3)), makeBox(Vec3::Ones()), makeCone(r, l)})
    EXPECT_TRUE(m.closed());
}

TEST(Mesh, removing_a_face_opens_it) {
  const Mesh box = makeBox(Vec3::Ones());
  auto faces = box.faces();
  faces.pop_back();
  EXPECT_FALSE(Mesh(box.vertices(), faces).closed());
}

TEST(Mesh, a_flipped_face_is_not_closed) {
  const Mesh box = makeBox(Vec3::Ones());
  auto faces = box.faces();
  std::swap(faces[0][1], faces[0][2]);
  EXPECT_FALSE(Mesh(box.vertices(), faces).closed());
}

TEST(Mesh, rejects_bad_indices_and_nan_vertices) {
  EXPECT_THROW(Mesh({Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()}, {{0, 1, 3}}), Error);
  EXPECT_THROW(Mesh({Vec3::Zero(), Vec3::UnitX(), Vec3(0, std::nan(""), 0)}, {{0, 1, 2}}), Error);
}

TEST(MeshSimplify, the_mug_at_1_mm_keeps_its_shape_with_fewer_triangles) {
  // Every kept vertex is an original one, and every original vertex lies within about the tolerance of
  // the simplified surface (meshoptimizer's error is an estimate, so 2× is allowed); 0 keeps the mesh.
  const Mesh mug = loadMesh(test::datasets() / "objects/mug/mesh.obj").mesh;
  const SimplifyResult s = simplifyMesh(mug, 0.001, 500);
  EXPECT_LT(s.mesh.numFaces(), mug.numFaces() / 4) << s.mesh.numFaces();
  EXPECT_GE(s.mesh.numFaces(), 500u);
  EXPECT_LE(s.error, 0.001);
  std::set<std::array<double, 3>> original;
  for (const Vec3& v : mug.vertices()) original.insert({v.x(), v.y(), v.z()});
  for (const Vec3& v : s.mesh.vertices()) EXPECT_TRUE(original.count({v.x(), v.y(), v.z()}));
  Scene scene;
  const int body = scene.addBody(std::make_shared<const Mesh>(s.mesh));
  scene.commit();
  double worst = 0.0;
  for (const Vec3& v : mug.vertices()) worst = std::max(worst, scene.closestPoint(v, body).distance);
  EXPECT_LE(worst, 0.002) << "the simplified mug strays " << worst << " m from the original";
  EXPECT_GT(worst, 0.0);  // it did simplify
  EXPECT_EQ(simplifyMesh(mug, 0.0).mesh.numFaces(), mug.numFaces());
  EXPECT_THROW(simplifyMesh(mug, -0.001), Error);
  EXPECT_THROW(simplifyMesh(mug, std::nan("")), Error);
  EXPECT_THROW(simplifyMesh(Mesh(), 0.001), Error);
}
