#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"

using namespace eigengrasp;

namespace {

// Independent reference: is the origin in the convex hull of the wrenches? Phase-1 simplex on
// Σλ = 1, Wλ = 0, λ ≥ 0 with Dantzig's rule (the library uses another formulation and Bland's rule).
bool originInHullLp(const std::vector<Wrench>& w) {
  const int n = static_cast<int>(w.size()), m = 7;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(m + 1, n + m + 1);
  for (int j = 0; j < n; ++j) {
    T.block(0, j, 6, 1) = w[j];
    T(6, j) = 1.0;
  }
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
  b[6] = 1.0;
  T.block(0, n, m, m).setIdentity();
  T.block(0, n + m, m, 1) = b;
  std::vector<int> basis(m);
  for (int i = 0; i < m; ++i) basis[i] = n + i;
  for (int j = 0; j < n + m + 1; ++j) T(m, j) = j >= n && j < n + m ? 0.0 : -T.topRows(m).col(j).sum();
  for (int iter = 0; iter < 10000; ++iter) {
    Eigen::Index enter;
    if (T.row(m).head(n + m).minCoeff(&enter) > -1e-12) break;
    int leave = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i)
      if (T(i, enter) > 1e-12 && T(i, n + m) / T(i, enter) < best) best = T(i, n + m) / T(i, enter), leave = i;
    if (leave < 0) break;
    T.row(leave) /= T(leave, enter);
    for (int i = 0; i <= m; ++i)
      if (i != leave) T.row(i) -= T(i, enter) * T.row(leave);
    basis[leave] = static_cast<int>(enter);
  }
  return -T(m, n + m) < 1e-9;
}

std::vector<Wrench> crossPolytope(double r) {
  std::vector<Wrench> w;
  for (int i = 0; i < 6; ++i)
    for (double s : {-r, r}) {
      Wrench e = Wrench::Zero();
      e[i] = s;
      w.push_back(e);
    }
  return w;
}

// Four contacts on each of the ±x faces of a box of half-size h (a squeeze between two flat fingers).
std::vector<WrenchContact> squeezedBox(double h, double mu) {
  std::vector<WrenchContact> c;
  for (double side : {-1.0, 1.0})
    for (double y : {-0.5 * h, 0.5 * h})
      for (double z : {-0.5 * h, 0.5 * h}) c.push_back({Vec3(side * h, y, z), Vec3(side, 0, 0), mu});
  return c;
}

std::vector<WrenchContact> sphereContacts(double r, double mu) {
  std::vector<WrenchContact> c;
  for (int i = 0; i < 3; ++i)
    for (double s : {-1.0, 1.0}) {
      Vec3 n = Vec3::Zero();
      n[i] = s;
      c.push_back({r * n, n, mu});
    }
  return c;
}

}  // namespace

TEST(EpsilonQuality, cross_polytope_and_cube_have_their_closed_forms) {
  const GraspQuality cross = epsilonQuality(crossPolytope(1.0));
  EXPECT_TRUE(cross.force_closure);
  EXPECT_NEAR(cross.epsilon, 1.0 / std::sqrt(6.0), 1e-12);  // facet Σxᵢ = 1
  EXPECT_NEAR(cross.volume, 64.0 / 720.0, 1e-12);           // 2⁶/6!
  std::vector<Wrench> cube;
  for (int k = 0; k < 64; ++k) {
    Wrench w;
    for (int i = 0; i < 6; ++i) w[i] = (k >> i) & 1 ? 1.0 : -1.0;
    cube.push_back(w);
  }
  const GraspQuality q = epsilonQuality(cube);
  EXPECT_NEAR(q.epsilon, 1.0, 1e-12);
  EXPECT_NEAR(q.volume, 64.0, 1e-9);
  // Shifting the cross-polytope off the origin by its inradius and more leaves the origin outside.
  std::vector<Wrench> shifted = crossPolytope(1.0);
  for (auto& w : shifted) w[0] += 1.5;
  EXPECT_FALSE(epsilonQuality(shifted).force_closure);
  EXPECT_FALSE(formClosure(shifted));
}

TEST(EpsilonQuality, box_squeezed_without_friction_is_not_closed_with_friction_it_is) {
  const Vec3 centre = Vec3::Zero();
  const GraspQuality frictionless = evaluateGrasp(squeezedBox(0.03, 0.0), 8, centre, 0.05);
  EXPECT_FALSE(frictionless.force_closure);
  EXPECT_LE(frictionless.epsilon, 0.0);
  EXPECT_FALSE(epsilonQuality(contactWrenches(squeezedBox(0.03, 0.0), 8, centre, 0.05)).force_closure);
  const GraspQuality frictional = evaluateGrasp(squeezedBox(0.03, 0.5), 8, centre, 0.05);
  EXPECT_TRUE(frictional.force_closure);
  EXPECT_GT(frictional.epsilon, 0.0);
  EXPECT_GT(frictional.volume, 0.0);
  // More friction, a better grasp.
  EXPECT_GT(evaluateGrasp(squeezedBox(0.03, 1.0), 8, centre, 0.05).epsilon, frictional.epsilon);
}

TEST(EpsilonQuality, symmetric_contacts_on_a_sphere) {
  // Frictionless: every force passes through the centre, no torque can be resisted.
  EXPECT_FALSE(evaluateGrasp(sphereContacts(0.05, 0.0), 8, Vec3::Zero(), 0.05).force_closure);
  // With friction, six contacts at ±x, ±y, ±z close the grasp, and ε does not depend on the frame.
  const GraspQuality q = evaluateGrasp(sphereContacts(0.05, 0.5), 8, Vec3::Zero(), 0.05);
  ASSERT_TRUE(q.force_closure);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Quaterniond rot = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Vec3 shift(n(rng), n(rng), n(rng));
    std::vector<WrenchContact> moved;
    for (auto c : sphereContacts(0.05, 0.5)) moved.push_back({rot * c.point + shift, rot * c.normal, c.mu});
    const GraspQuality m = evaluateGrasp(moved, 12, shift, 0.05);  // 12-edge cones: invariant to a few %
    const GraspQuality ref = evaluateGrasp(sphereContacts(0.05, 0.5), 12, Vec3::Zero(), 0.05);
    EXPECT_NEAR(m.epsilon, ref.epsilon, 0.05 * ref.epsilon);
  }
  // Scaling the object and the torque scale together changes nothing.
  std::vector<WrenchContact> big;
  for (auto c : sphereContacts(0.05, 0.5)) big.push_back({10.0 * c.point, c.normal, c.mu});
  EXPECT_NEAR(evaluateGrasp(big, 8, Vec3::Zero(), 0.5).epsilon, q.epsilon, 1e-9);
}

TEST(FormClosure, agrees_with_epsilon_and_an_independent_lp_on_random_contacts) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> mu(0.0, 1.0);
  int closed = 0, open = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<WrenchContact> contacts;
    const int k = 2 + trial % 5;  // 2..6 contacts on a unit sphere
    for (int i = 0; i < k; ++i) {
      const Vec3 p = Vec3(n(rng), n(rng), n(rng)).normalized();
      contacts.push_back({p, (p + 0.3 * Vec3(n(rng), n(rng), n(rng))).normalized(), mu(rng)});
    }
    const auto w = contactWrenches(contacts, 6, Vec3::Zero(), 1.0);
    const GraspQuality q = epsilonQuality(w);
    if (std::abs(q.epsilon) < 1e-9 && q.note.empty()) continue;  // on the boundary: either answer is right
    const bool lp = originInHullLp(w);
    EXPECT_EQ(formClosure(w), q.force_closure) << "trial " << trial << " ε=" << q.epsilon;
    if (q.force_closure) {
      EXPECT_TRUE(lp) << "trial " << trial;
    }
    if (!lp) {
      EXPECT_FALSE(q.force_closure) << "trial " << trial;
    }
    (q.force_closure ? closed : open)++;
  }
  EXPECT_GT(closed, 30);
  EXPECT_GT(open, 30);
}

TEST(WrenchSpace, bad_contacts_are_rejected) {
  EXPECT_THROW(contactWrenches({{Vec3::Zero(), Vec3::Zero(), 0.5}}, 8, Vec3::Zero(), 1.0), Error);
  EXPECT_THROW(contactWrenches({{Vec3::Zero(), Vec3::UnitX(), -1.0}}, 8, Vec3::Zero(), 1.0), Error);
  EXPECT_THROW(contactWrenches({{Vec3::Zero(), Vec3::UnitX(), 0.5}}, 2, Vec3::Zero(), 1.0), Error);
  EXPECT_THROW(contactWrenches({{Vec3::Zero(), Vec3::UnitX(), 0.5}}, 8, Vec3::Zero(), 0.0), Error);
  EXPECT_FALSE(epsilonQuality({}).force_closure);
}

TEST(FormClosure, force_only_test_agrees_with_the_3d_hull) {
  std::mt19937 rng(13);
  std::normal_distribution<double> n(0.0, 1.0);
  int closed = 0, open = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Vec3> forces;
    const int k = 3 + trial % 6;
    const Vec3 bias = trial % 2 ? Vec3(n(rng), n(rng), n(rng)) : Vec3::Zero();  // half the sets leave the origin out
    for (int i = 0; i < k; ++i) forces.push_back(Vec3(n(rng), n(rng), n(rng)) + 1.5 * bias);
    const GraspQuality q = forceEpsilonQuality(forces);
    if (std::abs(q.epsilon) < 1e-9 && q.note.empty()) continue;
    EXPECT_EQ(forceClosure(forces), q.force_closure) << "trial " << trial;
    (q.force_closure ? closed : open)++;
  }
  EXPECT_GT(closed, 30);
  EXPECT_GT(open, 30);
}
