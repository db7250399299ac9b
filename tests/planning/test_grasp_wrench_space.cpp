#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <limits>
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
  // epsilonQuality perturbs the wrenches by at most 5e-10 of the largest coordinate (general position).
  EXPECT_NEAR(cross.epsilon, 1.0 / std::sqrt(6.0), 1e-9);  // facet Σxᵢ = 1
  EXPECT_NEAR(cross.volume, 64.0 / 720.0, 1e-9);           // 2⁶/6!
  std::vector<Wrench> cube;
  for (int k = 0; k < 64; ++k) {
    Wrench w;
    for (int i = 0; i < 6; ++i) w[i] = (k >> i) & 1 ? 1.0 : -1.0;
    cube.push_back(w);
  }
  const GraspQuality q = epsilonQuality(cube);
  EXPECT_EQ(q.epsilon, epsilonQuality(cube).epsilon);  // the perturbation is the same every call
  EXPECT_NEAR(q.epsilon, 1.0, 1e-9);
  EXPECT_NEAR(q.volume, 64.0, 1e-6);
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

TEST(ForceEpsilon, own_3d_hull_matches_qhull_on_random_and_friction_cone_sets) {
  // Two kinds of input: Gaussian clouds (some with the origin outside), and what the potential-quality
  // energy builds, weighted 6-edge friction cones whose edges are coplanar per contact.
  std::mt19937 rng(29);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int closed = 0, open = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Vec3> forces;
    if (trial % 2 == 0) {
      const int k = 4 + trial % 120;
      const Vec3 bias = trial % 4 == 0 ? Vec3(n(rng), n(rng), n(rng)) : Vec3::Zero();
      for (int i = 0; i < k; ++i) forces.push_back(Vec3(n(rng), n(rng), n(rng)) + 1.5 * bias);
    } else {
      const int contacts = 3 + trial % 17;
      for (int c = 0; c < contacts; ++c) {
        const Vec3 normal = Vec3(n(rng), n(rng), n(rng)).normalized();
        const std::size_t first = forces.size();
        frictionConeEdges(normal, u(rng) < 0.5 ? 0.2 : 1.0, 6, forces);
        const double w = 0.25 + 1.75 * u(rng);
        for (std::size_t k = first; k < forces.size(); ++k) forces[k] *= w;
      }
    }
    const GraspQuality ours = forceEpsilonQuality(forces);
    const GraspQuality ref = forceEpsilonQualityQhull(forces);
    ASSERT_TRUE(ref.note.empty()) << "trial " << trial;
    ASSERT_TRUE(ours.note.empty()) << "trial " << trial;
    if (ref.force_closure || ours.force_closure) {
      // Where the origin is inside, ε is a distance to a facet: the same facet in both hulls.
      if (std::abs(ref.epsilon) > 1e-9) {
        EXPECT_EQ(ours.force_closure, ref.force_closure) << "trial " << trial;
      }
      if (ref.force_closure) {
        EXPECT_NEAR(ours.epsilon, ref.epsilon, 1e-9) << "trial " << trial;
      }
    } else {
      EXPECT_LE(ours.epsilon, 1e-9) << "trial " << trial;
    }
    EXPECT_NEAR(ours.volume, ref.volume, 1e-9 * std::max(1.0, ref.volume)) << "trial " << trial;
    (ref.force_closure ? closed : open)++;
  }
  EXPECT_GT(closed, 400);
  EXPECT_GT(open, 200);
}

TEST(ForceEpsilon, flat_and_tiny_sets_are_reported_not_closed) {
  EXPECT_FALSE(forceEpsilonQuality({Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitX()}).force_closure);
  const GraspQuality flat = forceEpsilonQuality({Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitX(), -Vec3::UnitY(), Vec3(0.3, 0.3, 0)});
  EXPECT_FALSE(flat.force_closure);
  EXPECT_FALSE(flat.note.empty());
  // The octahedron: ε = 1/√3, volume 4/3.
  const GraspQuality oct = forceEpsilonQuality({Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()});
  EXPECT_TRUE(oct.force_closure);
  EXPECT_NEAR(oct.epsilon, 1.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(oct.volume, 4.0 / 3.0, 1e-12);
  EXPECT_EQ(oct.facets, 8);
}

TEST(NonNegativeLeastSquares, meets_its_optimality_conditions_and_recovers_a_sparse_non_negative_solution) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int rows = 4 + trial % 9, cols = 3 + (trial * 7) % 11;
    Eigen::MatrixXd A(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) A(i, j) = n(rng);
    Eigen::VectorXd b(rows);
    for (int i = 0; i < rows; ++i) b[i] = n(rng);
    const Eigen::VectorXd x = nonNegativeLeastSquares(A, b);
    ASSERT_EQ(x.size(), cols);
    // Karush–Kuhn–Tucker: x ≥ 0, the gradient of ½|Ax − b|² is ≥ 0 everywhere and 0 where x > 0.
    const Eigen::VectorXd g = A.transpose() * (A * x - b);
    for (int j = 0; j < cols; ++j) {
      EXPECT_GE(x[j], 0.0) << "trial " << trial;
      EXPECT_GE(g[j], -1e-8) << "trial " << trial;
      if (x[j] > 1e-9) {
        EXPECT_NEAR(g[j], 0.0, 1e-8) << "trial " << trial;
      }
    }
    // A consistent system with a non-negative solution (full column rank): found exactly.
    if (rows >= cols) {
      Eigen::VectorXd truth(cols);
      for (int j = 0; j < cols; ++j) truth[j] = j % 3 == 0 ? 0.0 : std::abs(n(rng));
      EXPECT_LT((nonNegativeLeastSquares(A, A * truth) - truth).norm(), 1e-8) << "trial " << trial;
    }
  }
}

TEST(BalancedForces, antipodal_contacts_balance_equally_and_contacts_on_one_side_cannot) {
  // Two fingers pinching a sphere through its centre: equal and opposite, half the load each.
  const std::vector<WrenchContact> pinch{{Vec3(0.05, 0, 0), Vec3(1, 0, 0), 0.6}, {Vec3(-0.05, 0, 0), Vec3(-1, 0, 0), 0.6}};
  const BalancedForces p = balancedContactForces(pinch, 8, Vec3::Zero(), 0.05);
  ASSERT_EQ(p.forces.size(), 2u);
  EXPECT_LT(p.residual, 1e-6);
  EXPECT_NEAR(p.min_share, 0.5, 1e-3);
  EXPECT_LT((p.forces[0] + p.forces[1]).norm(), 1e-6);
  EXPECT_LT(p.forces[0].x(), 0.0);  // the hand pushes into the object
  // Three contacts on the top face of a box all push down: the net vertical force is the whole unit
  // normal load whatever the friction does, so the residual is at least 1.
  const std::vector<WrenchContact> top{{Vec3(0.01, 0, 0.03), Vec3::UnitZ(), 0.6}, {Vec3(-0.01, 0.01, 0.03), Vec3::UnitZ(), 0.6},
                                       {Vec3(0, -0.01, 0.03), Vec3::UnitZ(), 0.6}};
  EXPECT_GE(balancedContactForces(top, 8, Vec3::Zero(), 0.05).residual, 1.0 - 1e-9);
  // A form-closure grasp balances with every contact pressing (the six on a sphere, and the squeezed box).
  for (const auto& contacts : {sphereContacts(0.05, 0.5), squeezedBox(0.03, 0.5)}) {
    const BalancedForces b = balancedContactForces(contacts, 8, Vec3::Zero(), 0.05);
    EXPECT_LT(b.residual, 1e-6);
    EXPECT_GT(b.min_share, 0.01);
    double normal = 0.0;
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const double fn = -b.forces[i].dot(contacts[i].normal);
      EXPECT_GE(fn, -1e-12);
      // Inside the contact's cone: the tangential part at most μ × the normal part.
      EXPECT_LE((b.forces[i] + fn * contacts[i].normal).norm(), contacts[i].mu * fn + 1e-9);
      normal += fn;
    }
    EXPECT_NEAR(normal, 1.0, 1e-6);
  }
  EXPECT_TRUE(std::isinf(balancedContactForces({}, 8, Vec3::Zero(), 0.05).residual));
}

TEST(SoftContact, edges_lie_on_the_friction_ellipsoid_and_its_equator_is_the_point_cone) {
  const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
  const double mu = 0.6, gamma = 0.004;
  std::vector<Vec3> forces;
  std::vector<double> moments;
  softContactEdges(n, mu, gamma, forces, moments);
  ASSERT_EQ(forces.size(), static_cast<std::size_t>(kSoftContactEdges));
  ASSERT_EQ(moments.size(), forces.size());
  int poles = 0;
  for (std::size_t k = 0; k < forces.size(); ++k) {
    EXPECT_NEAR(forces[k].dot(n), 1.0, 1e-12);  // unit normal force
    const Vec3 t = forces[k] - n;
    EXPECT_NEAR(t.squaredNorm() / (mu * mu) + moments[k] * moments[k] / (gamma * gamma), 1.0, 1e-12);
    if (t.norm() < 1e-12) {
      ++poles;
      EXPECT_NEAR(std::abs(moments[k]), gamma, 1e-15);
    }
  }
  EXPECT_EQ(poles, 2);
  // The 8 edges on the equator are the point contact's 8-edge cone.
  std::vector<Vec3> cone;
  frictionConeEdges(n, mu, 8, cone);
  for (std::size_t k = 6; k < 14; ++k) {
    EXPECT_EQ(moments[k], 0.0);
    EXPECT_LT((forces[k] - cone[k - 6]).norm(), 1e-12);
  }
  // In the wrench space: a soft contact gives its 20 edges, the moment about its normal included.
  const WrenchContact soft{Vec3(0.02, 0, 0), Vec3::UnitX(), mu, gamma};
  EXPECT_EQ(contactEdgeCount(soft, 8), kSoftContactEdges);
  EXPECT_EQ(contactEdgeCount({Vec3::Zero(), Vec3::UnitX(), mu, 0.0}, 8), 8);
  EXPECT_EQ(contactEdgeCount({Vec3::Zero(), Vec3::UnitX(), 0.0, gamma}, 8), 1);  // frictionless: no torsion either
  const auto w = contactWrenches({soft}, 8, Vec3::Zero(), 0.05);
  ASSERT_EQ(w.size(), static_cast<std::size_t>(kSoftContactEdges));
  EXPECT_LT((w[0] - (Wrench() << -1, 0, 0, -gamma / 0.05, 0, 0).finished()).norm(), 1e-12);  // the pole: −x force, moment about −x
  EXPECT_THROW(contactWrenches({{Vec3::Zero(), Vec3::UnitX(), mu, -0.001}}, 8, Vec3::Zero(), 0.05), Error);
}

TEST(SoftContact, two_soft_fingers_pinching_a_box_close_two_point_fingers_do_not) {
  // Two fingers on opposite faces of a 6 cm box, through its centre. Point contacts cannot resist a
  // moment about the line between them; soft patches can, up to 2γ per unit squeeze.
  const double rho = 0.05, mu = 0.5;
  auto pinch = [&](double gamma) {
    return std::vector<WrenchContact>{{Vec3(0.03, 0, 0), Vec3::UnitX(), mu, gamma}, {Vec3(-0.03, 0, 0), -Vec3::UnitX(), mu, gamma}};
  };
  const auto point = contactWrenches(pinch(0.0), 8, Vec3::Zero(), rho);
  EXPECT_FALSE(formClosure(point));
  EXPECT_FALSE(epsilonQuality(point).force_closure);
  const GraspQuality soft = evaluateGrasp(pinch(0.005), 8, Vec3::Zero(), rho);
  EXPECT_TRUE(soft.force_closure);
  EXPECT_GT(soft.epsilon, 0.0);
  EXPECT_TRUE(originInHullLp(contactWrenches(pinch(0.005), 8, Vec3::Zero(), rho)));  // the independent LP agrees
  // ε falls with the torsional coefficient, and never exceeds the moment the patches can resist about
  // the pinch axis (γ/ρ per unit normal force: the hull reaches no farther along that moment).
  double previous = std::numeric_limits<double>::infinity();
  for (double gamma : {0.02, 0.01, 0.005, 0.0025, 0.001}) {
    const GraspQuality q = evaluateGrasp(pinch(gamma), 8, Vec3::Zero(), rho);
    ASSERT_TRUE(q.force_closure) << gamma;
    EXPECT_LT(q.epsilon, previous) << gamma;
    EXPECT_LE(q.epsilon, gamma / rho + 1e-12) << gamma;
    previous = q.epsilon;
  }
  // The balanced forces of the soft pinch: equal and opposite, half the load each.
  const BalancedForces b = balancedContactForces(pinch(0.005), 8, Vec3::Zero(), rho);
  EXPECT_LT(b.residual, 1e-6);
  EXPECT_NEAR(b.min_share, 0.5, 1e-3);
}
