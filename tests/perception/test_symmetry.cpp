// A model's symmetries (symmetry.hpp): found on shapes whose groups are known, lost to a small feature
// that breaks them, and the pose error up to them.
#include <gtest/gtest.h>

#include <cmath>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/perception/symmetry.hpp"

using namespace eigengrasp;

namespace {
// Placed off the origin and turned, so that neither the frame's axes nor its origin give the answer.
const Transform kPlace = makeTransform(Vec3(0.03, -0.02, 0.05), rotationFromRpy(0.3, -0.2, 0.7));

int orderAbout(const ModelSymmetry& s, const Vec3& axis) {
  for (const SymmetryAxis& a : s.axes)
    if (std::abs(a.axis.dot(axis.normalized())) > 0.99) return a.order;
  return -1;
}

bool inGroup(const ModelSymmetry& s, const Mat3& R) {
  for (const Mat3& Q : s.rotations)
    if ((Q - R).norm() < 0.05) return true;
  return false;
}
}  // namespace

TEST(Symmetry, ABoxHasItsThreeHalfTurns) {
  const ModelSymmetry s = detectSymmetry(makeBox(Vec3(0.08, 0.12, 0.05)).transformed(kPlace));
  EXPECT_EQ(s.kind(), SymmetryKind::Discrete);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(orderAbout(s, kPlace.linear().col(i)), 2) << s.describe();
  ASSERT_EQ(s.rotations.size(), 4u) << s.describe();
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(inGroup(s, Eigen::AngleAxisd(M_PI, kPlace.linear().col(i)).toRotationMatrix())) << s.describe() << " " << i;
  for (const SymmetryAxis& a : s.axes) EXPECT_LT((a.point - kPlace.translation()).norm(), 2e-3);
}

TEST(Symmetry, ASquarePrismIsFourFoldAndACubeHasTheCubesGroup) {
  const ModelSymmetry prism = detectSymmetry(makeBox(Vec3(0.06, 0.06, 0.1)).transformed(kPlace));
  EXPECT_EQ(orderAbout(prism, kPlace.linear().col(2)), 4) << prism.describe();
  EXPECT_EQ(prism.rotations.size(), 8u);  // D4
  // A cube's face normals turned 30° off the frame's axes: found by the scan across its first axis.
  const Transform T = makeTransform(Vec3::Zero(), Eigen::AngleAxisd(0.5, Vec3::UnitZ()).toRotationMatrix());
  const ModelSymmetry cube = detectSymmetry(makeBox(Vec3(0.06, 0.06, 0.06)).transformed(T));
  EXPECT_EQ(cube.rotations.size(), 24u) << cube.describe();
}

TEST(Symmetry, ACylinderTurnsFreelyAndFlipsAndASphereIsSpherical) {
  const ModelSymmetry can = detectSymmetry(makeCylinder(0.04, 0.1, 96).transformed(kPlace));
  EXPECT_EQ(can.kind(), SymmetryKind::Continuous) << can.describe();
  ASSERT_NE(can.continuousAxis(), nullptr);
  EXPECT_GT(std::abs(can.continuousAxis()->axis.dot(kPlace.linear().col(2))), 0.999);
  EXPECT_EQ(can.rotations.size(), 2u);  // and the half turn that flips it
  const ModelSymmetry cone = detectSymmetry(makeCone(0.04, 0.1, 96).transformed(kPlace));
  EXPECT_EQ(cone.kind(), SymmetryKind::Continuous) << cone.describe();
  EXPECT_EQ(cone.rotations.size(), 1u);  // a cone does not flip
  EXPECT_EQ(detectSymmetry(makeSphere(0.05, 32, 64)).kind(), SymmetryKind::Spherical);
}

TEST(Symmetry, ASmallFeatureBreaksIt) {
  // A mug-like cylinder with a 1.5 × 1.5 × 4 cm handle: no turn about its axis carries the handle.
  Mesh mug = makeCylinder(0.04, 0.1, 96);
  mug.append(makeBox(Vec3(0.015, 0.015, 0.04)).transformed(makeTransform(Vec3(0.0475, 0.0, 0.0), Mat3::Identity())));
  const ModelSymmetry s = detectSymmetry(mug.transformed(kPlace));
  EXPECT_NE(s.kind(), SymmetryKind::Continuous) << s.describe();
  // The half turn about the handle's own plane (it flips the can end for end) still carries it.
  EXPECT_LE(s.rotations.size(), 2u) << s.describe();
  // A box with a 2 cm knob (5 % of its surface) on one face keeps only the half turn about that face's normal.
  Mesh knobbed = makeBox(Vec3(0.08, 0.12, 0.05));
  knobbed.append(makeBox(Vec3(0.02, 0.02, 0.02)).transformed(makeTransform(Vec3(0.0, 0.0, 0.035), Mat3::Identity())));
  const ModelSymmetry k = detectSymmetry(knobbed.transformed(kPlace));
  EXPECT_EQ(k.rotations.size(), 2u) << k.describe();
  EXPECT_EQ(orderAbout(k, kPlace.linear().col(2)), 2);
}

TEST(Symmetry, AScanIsItsPoints) {
  const PointCloud box = sampleSurface(makeBox(Vec3(0.08, 0.12, 0.05)).transformed(kPlace), 0.002);
  const ModelSymmetry s = detectSymmetry(box);
  EXPECT_EQ(s.rotations.size(), 4u) << s.describe();
}

TEST(Symmetry, TheErrorUpToSymmetry) {
  const Mat3 R = rotationFromRpy(0.4, 0.1, -0.9);
  const ModelSymmetry box = detectSymmetry(makeBox(Vec3(0.08, 0.12, 0.05)));
  for (const Mat3& S : box.rotations) EXPECT_LT(rotationErrorUpToSymmetry(box, R * S, R), 1e-6);
  // A turn that is not in the group keeps its angle (a quarter turn of a box is no symmetry).
  EXPECT_NEAR(rotationErrorUpToSymmetry(box, R * Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix(), R), M_PI / 2, 1e-6);
  EXPECT_NEAR(rotationErrorUpToSymmetry(box, R * Eigen::AngleAxisd(0.05, Vec3::UnitX()).toRotationMatrix(), R), 0.05, 1e-6);
  // About a continuous axis, only the axis's direction counts.
  const ModelSymmetry can = detectSymmetry(makeCylinder(0.04, 0.1, 96));
  const Vec3 axis = can.continuousAxis()->axis;
  EXPECT_LT(rotationErrorUpToSymmetry(can, R * Eigen::AngleAxisd(1.3, axis).toRotationMatrix(), R), 1e-6);
  EXPECT_NEAR(rotationErrorUpToSymmetry(can, R * Eigen::AngleAxisd(0.1, axis.unitOrthogonal()).toRotationMatrix(), R), 0.1, 1e-3);
  // An axis the view left open by 0.06 rad: a tilt counts only beyond that, and none below it.
  ModelSymmetry open = can;
  open.open_in_view = true;
  open.axis_open = 0.06;
  EXPECT_NEAR(rotationErrorUpToSymmetry(open, R * Eigen::AngleAxisd(0.1, axis.unitOrthogonal()).toRotationMatrix(), R), 0.04, 1e-3);
  EXPECT_EQ(rotationErrorUpToSymmetry(open, R * Eigen::AngleAxisd(0.05, axis.unitOrthogonal()).toRotationMatrix(), R), 0.0);
  EXPECT_NE(open.describe().find("its axis within 3°"), std::string::npos) << open.describe();
  // No symmetry: the plain angle.
  const ModelSymmetry none;
  EXPECT_NEAR(rotationErrorUpToSymmetry(none, R * Eigen::AngleAxisd(2.0, Vec3::UnitY()).toRotationMatrix(), R), 2.0, 1e-6);
}

TEST(Symmetry, BadInput) {
  EXPECT_THROW(detectSymmetry(Mesh{}), Error);
  EXPECT_THROW(detectSymmetry(PointCloud{}), Error);
  SymmetryOptions o;
  o.samples = 3;
  EXPECT_THROW(detectSymmetry(makeBox(Vec3(0.1, 0.1, 0.1)), o), Error);
  o = {};
  o.outlier_share = 1.5;
  EXPECT_THROW(detectSymmetry(makeBox(Vec3(0.1, 0.1, 0.1)), o), Error);
}
