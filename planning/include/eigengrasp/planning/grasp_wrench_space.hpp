#pragma once
/// \file grasp_wrench_space.hpp
/// The grasp wrench space of a set of frictional point and soft-finger contacts, its ε (L1) and volume
/// quality, and a fast form-closure test (Ferrari & Canny; GraspIt!'s QualEpsilon/QualVolume with "L1
/// Norm", its PointContact and SoftContact).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "eigengrasp/core/transform.hpp"

namespace eigengrasp {

/// A contact on the object: where the hand pushes and how.
struct WrenchContact {
  Vec3 point{Vec3::Zero()};   ///< object frame, m
  Vec3 normal{Vec3::UnitZ()}; ///< object's outward surface normal at the point (the hand pushes along −normal)
  double mu = 0.5;            ///< Coulomb friction coefficient, ≥ 0
  /// Soft-finger torsional friction γ, m: the contact patch resists a moment about its normal of up to
  /// γ × its normal force (MuJoCo's torsional coefficient, condim 4). 0: a point contact. A soft contact
  /// (γ > 0 and μ > 0) is linearised as GraspIt!'s SoftContact: kSoftContactEdges edges on 5 latitudes
  /// of the friction ellipsoid with semi-axes (μ, μ, γ) over (tangential force, tangential force, moment).
  double torsion = 0.0;
};

/// A soft contact's edges: 1 + 5 + 8 + 5 + 1 on the latitudes 90°, 45°, 0°, −45°, −90°.
constexpr int kSoftContactEdges = 20;
/// The edges contactWrenches gives a contact: 1 frictionless, kSoftContactEdges soft, else cone_edges.
int contactEdgeCount(const WrenchContact& contact, int cone_edges);

using Wrench = Eigen::Matrix<double, 6, 1>;

struct GraspQuality {
  bool force_closure = false;  ///< the origin lies strictly inside the hull
  double epsilon = 0.0;        ///< radius of the largest origin-centred ball inside the hull (≤ 0: not closed)
  double volume = 0.0;         ///< 6-D volume of the hull (0 when it is flat)
  int wrenches = 0;
  int facets = 0;
  std::string note;            ///< why the hull was not built (too few wrenches, flat input), if so
};

/// The kSoftContactEdges edges of a soft contact with unit normal force along `n`: (force, moment about
/// n) pairs on the boundary of {(f_t/μ)² + (m_n/γ)² ≤ 1}, each GraspIt!'s latitude direction scaled onto
/// it (SoftContact's ellipsoid). Appends to `forces` and `moments`.
void softContactEdges(const Vec3& n, double mu, double torsion, std::vector<Vec3>& forces, std::vector<double>& moments);

/// The m edges of a linearised Coulomb cone around the unit force direction `n`: n + μ(cos aₖ t₁ + sin aₖ t₂),
/// aₖ = 2πk/m, with (t₁, t₂) a fixed tangent basis of n. Appends to `out`.
void frictionConeEdges(const Vec3& n, double mu, int m, std::vector<Vec3>& out);

/// Builds the primitive wrenches: each contact's friction cone with `cone_edges` edges (a soft contact's
/// ellipsoid with kSoftContactEdges), unit normal force, torques about `center` divided by
/// `torque_scale` (GraspIt!: the object's max radius); contactEdgeCount(c) consecutive wrenches a contact.
std::vector<Wrench> contactWrenches(const std::vector<WrenchContact>& contacts, int cone_edges, const Vec3& center,
                                    double torque_scale);

/// Fast test: is the origin strictly inside the convex hull of the wrenches? A rank check plus a small
/// linear program (a positive combination of all wrenches that sums to zero), no hull.
bool formClosure(const std::vector<Wrench>& wrenches);

/// ε and volume from the convex hull (qhull, reentrant libqhull_r: no global lock, thread-safe). The
/// wrenches are first moved, the same way every call, by at most 5e-10 of their largest coordinate into
/// general position (twice as fast for soft contacts); ε and volume are exact to that, and an ε within
/// 1e-8 of that coordinate counts as no closure (the edge of closure stays outside).
GraspQuality epsilonQuality(const std::vector<Wrench>& wrenches);

/// The same test in the 3-D force space (GraspIt!'s potential-quality energy).
bool forceClosure(const std::vector<Vec3>& forces);

/// ε and volume of the force-only (3-D) hull, as GraspIt!'s potential-quality energy uses it: a small
/// incremental hull of our own (qhull's set-up costs more than the whole hull at these sizes).
GraspQuality forceEpsilonQuality(const std::vector<Vec3>& forces);
/// The same from qhull: the reference the tests hold forceEpsilonQuality to.
GraspQuality forceEpsilonQualityQhull(const std::vector<Vec3>& forces);

/// Contact forces that balance each other: the internal forces a grasp can hold without any load.
struct BalancedForces {
  std::vector<Vec3> forces;  ///< per contact, the force the hand applies (object frame), N per unit total normal force
  double residual = 0.0;     ///< |net wrench| (torques divided by the torque scale) per unit total normal force
  double min_share = 0.0;    ///< the smallest contact's share of the total normal force
};

/// The forces inside each contact's linearised cone (`cone_edges` edges), of total normal force 1, whose
/// net wrench about `center` is least (non-negative least squares over the cone edges' weights, with a
/// small penalty that spreads the load over the contacts). A form-closure grasp balances (residual ≈ 0)
/// with every contact pressing; contacts all on one side of the object leave a residual of the order of 1.
BalancedForces balancedContactForces(const std::vector<WrenchContact>& contacts, int cone_edges, const Vec3& center,
                                     double torque_scale);

/// Lawson and Hanson's non-negative least squares: argmin |A x − b|, x ≥ 0. Bounded (3 × columns outer
/// iterations).
Eigen::VectorXd nonNegativeLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

/// Convenience: wrenches, the fast test, and the hull only when the test passes.
GraspQuality evaluateGrasp(const std::vector<WrenchContact>& contacts, int cone_edges, const Vec3& center,
                           double torque_scale);

}  // namespace eigengrasp
