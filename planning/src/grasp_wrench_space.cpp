#include "eigengrasp/planning/grasp_wrench_space.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <Eigen/Dense>
#include <algorithm>
#include <cstdint>
#include <array>
#include <limits>
#include <vector>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

void frictionConeEdges(const Vec3& n, double mu, int m, std::vector<Vec3>& out) {
  const Vec3 t1 = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
  const Vec3 t2 = n.cross(t1);
  for (int k = 0; k < m; ++k) {
    const double a = 2.0 * std::numbers::pi * k / m;
    out.push_back(n + mu * (std::cos(a) * t1 + std::sin(a) * t2));
  }
}

void softContactEdges(const Vec3& n, double mu, double torsion, std::vector<Vec3>& forces, std::vector<double>& moments) {
  const Vec3 t1 = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
  const Vec3 t2 = n.cross(t1);
  constexpr std::array<int, 5> count{1, 5, 8, 5, 1};
  constexpr std::array<double, 5> latitude{90.0, 45.0, 0.0, -45.0, -90.0};
  for (std::size_t l = 0; l < count.size(); ++l) {
    const double phi = latitude[l] * std::numbers::pi / 180.0;
    for (int k = 0; k < count[l]; ++k) {
      const double theta = 2.0 * std::numbers::pi * k / count[l];
      const double dx = std::cos(theta) * std::cos(phi), dy = std::sin(theta) * std::cos(phi), dm = std::sin(phi);
      // The direction scaled onto the ellipsoid's surface.
      const double s = 1.0 / std::sqrt((dx * dx + dy * dy) / (mu * mu) + dm * dm / (torsion * torsion));
      forces.push_back(n + s * (dx * t1 + dy * t2));
      moments.push_back(s * dm);
    }
  }
}

int contactEdgeCount(const WrenchContact& c, int m) {
  if (c.mu == 0.0) return 1;
  return c.torsion > 0.0 ? kSoftContactEdges : m;
}

std::vector<Wrench> contactWrenches(const std::vector<WrenchContact>& contacts, int m, const Vec3& center, double scale) {
  if (m < 3) throw Error(ErrorCode::InvalidArgument, "wrench space", "a friction cone needs at least 3 edges");
  if (!(scale > 0.0)) throw Error(ErrorCode::InvalidArgument, "wrench space", "torque scale must be positive");
  std::vector<Wrench> out;
  out.reserve(contacts.size() * static_cast<std::size_t>(std::max(m, kSoftContactEdges)));
  std::vector<Vec3> edges;
  std::vector<double> moments;
  for (const auto& c : contacts) {
    if (!c.point.allFinite() || !c.normal.allFinite() || !std::isfinite(c.mu) || c.mu < 0.0 || c.normal.norm() < 1e-12 ||
        !std::isfinite(c.torsion) || c.torsion < 0.0)
      throw Error(ErrorCode::InvalidArgument, "wrench space", "a contact has a non-finite point, a zero normal, μ < 0 or torsion < 0");
    edges.clear();
    moments.clear();
    // The force the hand applies points into the object; frictionless: the normal force only.
    const Vec3 n = -c.normal.normalized();
    const int count = contactEdgeCount(c, m);
    if (count == kSoftContactEdges && c.torsion > 0.0) softContactEdges(n, c.mu, c.torsion, edges, moments);
    else frictionConeEdges(n, c.mu, count, edges);
    for (std::size_t k = 0; k < edges.size(); ++k) {
      Wrench w;
      w.head<3>() = edges[k];
      w.tail<3>() = ((c.point - center).cross(edges[k]) + (moments.empty() ? 0.0 : moments[k]) * n) / scale;
      out.push_back(w);
    }
  }
  return out;
}

namespace {

// Phase-1 simplex with Bland's rule on A x = b, x ≥ 0 (b ≥ 0 after sign flips): feasible? Dense and small
// (6 rows); the iteration cap is far above what Bland's rule needs and keeps it from ever looping.
bool feasible(const Eigen::MatrixXd& A, const Eigen::VectorXd& b_in) {
  const Eigen::Index m = A.rows(), n = A.cols();
  // Tableau [A I | b] with rows flipped so b ≥ 0, objective: minimise the sum of the artificials. Reused
  // per thread (the potential-quality energy solves one per annealing step).
  thread_local Eigen::MatrixXd T;
  T.setZero(m + 1, n + m + 1);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double sign = b_in[i] < 0 ? -1.0 : 1.0;
    T.row(i).head(n) = sign * A.row(i);
    T(i, n + m) = sign * b_in[i];
  }
  T.block(0, n, m, m).setIdentity();
  std::vector<Eigen::Index> basis(static_cast<std::size_t>(m));
  for (Eigen::Index i = 0; i < m; ++i) basis[i] = n + i;
  for (Eigen::Index j = 0; j < n; ++j) T(m, j) = -T.col(j).head(m).sum();  // reduced costs
  T(m, n + m) = -T.col(n + m).head(m).sum();
  const double tol = 1e-10 * (1.0 + T.col(n + m).head(m).cwiseAbs().maxCoeff());
  for (int iter = 0; iter < 50 * (n + m); ++iter) {
    Eigen::Index enter = -1;
    for (Eigen::Index j = 0; j < n + m; ++j)
      if (T(m, j) < -1e-12) { enter = j; break; }  // Bland: the first improving column
    if (enter < 0) break;
    Eigen::Index leave = -1;
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < m; ++i) {
      if (T(i, enter) <= 1e-12) continue;
      const double ratio = T(i, n + m) / T(i, enter);
      if (ratio < best - 1e-15 || (std::abs(ratio - best) <= 1e-15 && basis[i] < basis[leave])) {
        best = ratio;
        leave = i;
      }
    }
    if (leave < 0) break;  // unbounded cannot happen in phase 1; stop safely
    T.row(leave) /= T(leave, enter);
    for (Eigen::Index i = 0; i <= m; ++i)
      if (i != leave && T(i, enter) != 0.0) T.row(i) -= T(i, enter) * T.row(leave);
    basis[leave] = enter;
  }
  return -T(m, n + m) <= tol;
}

struct NullFile {
  FILE* f = std::fopen("/dev/null", "w");
  ~NullFile() {
    if (f) std::fclose(f);
  }
};

}  // namespace

namespace {
// The origin is strictly inside the hull of the columns of W (d rows): rank d and a strictly positive
// combination summing to zero. Scale so λ ≥ 1 and write λ = 1 + x, x ≥ 0: W x = −W·1.
bool originStrictlyInside(const Eigen::MatrixXd& W) {
  if (W.cols() < W.rows() + 1) return false;  // a d-D interior needs at least d + 1 points
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
  qr.setThreshold(1e-9);
  if (qr.rank() < W.rows()) return false;
  return feasible(W, -W.rowwise().sum());
}
}  // namespace

bool formClosure(const std::vector<Wrench>& w) {
  Eigen::MatrixXd W(6, static_cast<Eigen::Index>(w.size()));
  for (std::size_t i = 0; i < w.size(); ++i) W.col(static_cast<Eigen::Index>(i)) = w[i];
  return originStrictlyInside(W);
}

bool forceClosure(const std::vector<Vec3>& forces) {
  // Rank 3 from the 3×3 scatter matrix (its smallest eigenvalue, relative to the largest), then the LP.
  // Buffers are reused per thread: the potential-quality energy calls this every annealing step.
  if (forces.size() < 4) return false;
  Mat3 S = Mat3::Zero();
  for (const auto& f : forces) S.noalias() += f * f.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> es(S, Eigen::EigenvaluesOnly);
  if (!(es.eigenvalues()[0] > 1e-18 * std::max(es.eigenvalues()[2], 1e-300))) return false;
  thread_local Eigen::MatrixXd W;
  W.resize(3, static_cast<Eigen::Index>(forces.size()));
  for (std::size_t i = 0; i < forces.size(); ++i) W.col(static_cast<Eigen::Index>(i)) = forces[i];
  return feasible(W, -W.rowwise().sum());
}

namespace {

// One qhull run; false if qhull failed (precision or flat input).
bool runHull(std::vector<coordT> points, int dim, const char* options, GraspQuality& q) {
  thread_local NullFile null_file;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, null_file.f);
  std::string flags = std::string("qhull ") + options;
  const int code = qh_new_qhull(qh, dim, static_cast<int>(points.size()) / dim, points.data(), False, flags.data(), nullptr,
                                null_file.f);
  if (code == 0) {
    double eps = std::numeric_limits<double>::infinity();
    q.facets = 0;
    facetT* facet;
    FORALLfacets {
      eps = std::min(eps, -facet->offset);  // facet: normal·x + offset = 0, outward unit normal
      ++q.facets;
    }
    q.epsilon = eps;
    q.volume = qh->totvol;
    q.force_closure = eps > 0.0;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return code == 0;
}

// ε and volume of the hull of n points in `dim` dimensions (qhull, reentrant). Without pre-merging
// ("Q0") the 6-D hull is about 3× faster; on the precision errors that nearly coplanar input can cause
// there, qhull's default merging ("Qt" alone) is the fallback.
GraspQuality hullQuality(const std::vector<coordT>& points, int dim) {
  GraspQuality q;
  q.wrenches = static_cast<int>(points.size()) / dim;
  if (q.wrenches < dim + 1) {
    q.note = "too few wrenches to span a hull";
    return q;
  }
  if (!runHull(points, dim, "Qt Q0 FA", q) && !runHull(points, dim, "Qt FA", q))
    q.note = "the wrenches are flat (qhull found no initial simplex)";
  return q;
}

}  // namespace

GraspQuality epsilonQuality(const std::vector<Wrench>& w) {
  std::vector<coordT> points(6 * w.size());
  double scale = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i)
    for (int k = 0; k < 6; ++k) points[6 * i + k] = w[i][k], scale = std::max(scale, std::abs(w[i][k]));
  // Degenerate input (a contact's cone edges lie in a 3-D or 4-D subspace of the wrench space) is what
  // makes the 6-D hull slow (two soft pads: 9 → 4 ms); a fixed perturbation of at most kJoggle/2 of the
  // largest coordinate puts the points in general position (as qhull's joggle 'QJ' does, but the same
  // every run). It moves ε by less than kJoggle × that coordinate, so an ε within 10 kJoggle of 0 (a grasp
  // on the edge of closure, such as a frictionless squeeze) is not closure.
  constexpr double kJoggle = 1e-9;
  std::uint64_t state = 0x9E3779B97F4A7C15ULL;
  for (auto& x : points) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    x += scale * kJoggle * (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5);
  }
  GraspQuality q = hullQuality(points, 6);
  if (q.epsilon <= 10.0 * kJoggle * scale) q.force_closure = false;
  return q;
}

GraspQuality forceEpsilonQualityQhull(const std::vector<Vec3>& forces) {
  std::vector<coordT> points(3 * forces.size());
  for (std::size_t i = 0; i < forces.size(); ++i)
    for (int k = 0; k < 3; ++k) points[3 * i + k] = forces[i][k];
  return hullQuality(points, 3);
}

namespace {

// A triangle of the 3-D hull: corners (counter-clockwise seen from outside) and its plane n·x = d, |n| = 1.
struct Face {
  std::array<int, 3> v;
  Vec3 n;
  double d;
};

bool makeFace(const std::vector<Vec3>& p, int a, int b, int c, Face& f) {
  const Vec3 n = (p[b] - p[a]).cross(p[c] - p[a]);
  const double len = n.norm();
  if (!(len > 0.0)) return false;
  f.v = {a, b, c};
  f.n = n / len;
  f.d = f.n.dot(p[a]);
  return true;
}

}  // namespace

GraspQuality forceEpsilonQuality(const std::vector<Vec3>& forces) {
  // Incremental convex hull (Clarkson–Shor style, without conflict lists: the sets are small, ≤ a few
  // hundred points). A point within `tol` of a face's plane does not see it, so near-coplanar points (a
  // friction cone's edges share a plane) merge into existing faces instead of making slivers.
  GraspQuality q;
  const int n = static_cast<int>(forces.size());
  q.wrenches = n;
  if (n < 4) {
    q.note = "too few wrenches to span a hull";
    return q;
  }
  double scale = 0.0;
  for (const auto& f : forces) scale = std::max(scale, f.cwiseAbs().maxCoeff());
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    q.note = "the wrenches are flat (no initial simplex)";
    return q;
  }
  const double tol = 1e-10 * scale;
  const std::vector<Vec3>& p = forces;
  // Initial tetrahedron from extreme points.
  int i0 = 0;
  for (int i = 1; i < n; ++i)
    if (p[i].x() < p[i0].x()) i0 = i;
  int i1 = -1, i2 = -1, i3 = -1;
  double best = 0.0;
  for (int i = 0; i < n; ++i)
    if (const double d = (p[i] - p[i0]).norm(); d > best) best = d, i1 = i;
  if (i1 < 0 || best <= tol) return q.note = "the wrenches are flat (no initial simplex)", q;
  best = 0.0;
  const Vec3 axis = (p[i1] - p[i0]).normalized();
  for (int i = 0; i < n; ++i) {
    const Vec3 r = p[i] - p[i0];
    if (const double d = (r - r.dot(axis) * axis).norm(); d > best) best = d, i2 = i;
  }
  if (i2 < 0 || best <= tol) return q.note = "the wrenches are flat (no initial simplex)", q;
  best = 0.0;
  const Vec3 normal = (p[i1] - p[i0]).cross(p[i2] - p[i0]).normalized();
  for (int i = 0; i < n; ++i)
    if (const double d = std::abs(normal.dot(p[i] - p[i0])); d > best) best = d, i3 = i;
  if (i3 < 0 || best <= tol) return q.note = "the wrenches are flat (no initial simplex)", q;
  const Vec3 inner = 0.25 * (p[i0] + p[i1] + p[i2] + p[i3]);
  thread_local std::vector<Face> faces, kept;
  thread_local std::vector<std::pair<int, int>> edges;
  faces.clear();
  const int tet[4][3] = {{i0, i1, i2}, {i0, i3, i1}, {i1, i3, i2}, {i2, i3, i0}};
  for (const auto& t : tet) {
    Face f;
    makeFace(p, t[0], t[1], t[2], f);
    if (f.n.dot(inner) > f.d) makeFace(p, t[0], t[2], t[1], f);  // outward
    faces.push_back(f);
  }
  for (int i = 0; i < n; ++i) {
    if (i == i0 || i == i1 || i == i2 || i == i3) continue;
    edges.clear();
    kept.clear();
    for (const Face& f : faces) {
      if (f.n.dot(p[i]) - f.d > tol)
        for (int k = 0; k < 3; ++k) edges.emplace_back(f.v[k], f.v[(k + 1) % 3]);
      else
        kept.push_back(f);
    }
    if (edges.empty()) continue;  // inside (or on) the hull so far
    // The horizon: edges of visible faces whose twin belongs to no visible face. Each becomes a new face
    // with the point, keeping its orientation.
    for (const auto& [a, b] : edges) {
      bool twin = false;
      for (const auto& e : edges)
        if (e.first == b && e.second == a) {
          twin = true;
          break;
        }
      if (twin) continue;
      Face f;
      if (makeFace(p, a, b, i, f)) kept.push_back(f);
    }
    std::swap(faces, kept);
  }
  double eps = std::numeric_limits<double>::infinity(), volume = 0.0;
  for (const Face& f : faces) {
    eps = std::min(eps, f.d);  // distance from the origin to the face's plane (negative: origin outside)
    const Vec3 c = (p[f.v[1]] - p[f.v[0]]).cross(p[f.v[2]] - p[f.v[0]]);
    volume += c.dot(p[f.v[0]] - inner) / 6.0;  // tetrahedron from an interior point
  }
  q.facets = static_cast<int>(faces.size());
  q.epsilon = eps;
  q.volume = volume;
  q.force_closure = eps > 0.0;
  return q;
}

GraspQuality evaluateGrasp(const std::vector<WrenchContact>& contacts, int cone_edges, const Vec3& center, double scale) {
  const std::vector<Wrench> w = contactWrenches(contacts, cone_edges, center, scale);
  if (!formClosure(w)) {
    GraspQuality q;
    q.wrenches = static_cast<int>(w.size());
    q.note = "not force closure (fast test)";
    return q;
  }
  return epsilonQuality(w);
}

Eigen::VectorXd nonNegativeLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::Index n = A.cols();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<char> passive(static_cast<std::size_t>(n), 0);
  const double tol = 1e-12 * std::max(1.0, A.cwiseAbs().maxCoeff()) * std::max<Eigen::Index>(1, n);
  auto solvePassive = [&](Eigen::VectorXd& s) {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < n; ++j)
      if (passive[static_cast<std::size_t>(j)]) idx.push_back(j);
    Eigen::MatrixXd Ap(A.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) Ap.col(static_cast<Eigen::Index>(k)) = A.col(idx[k]);
    const Eigen::VectorXd sp = Ap.colPivHouseholderQr().solve(b);
    s.setZero(n);
    for (std::size_t k = 0; k < idx.size(); ++k) s[idx[k]] = sp[static_cast<Eigen::Index>(k)];
  };
  Eigen::VectorXd s(n);
  for (Eigen::Index outer = 0; outer < 3 * n; ++outer) {
    const Eigen::VectorXd w = A.transpose() * (b - A * x);
    Eigen::Index enter = -1;
    double best = tol;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[static_cast<std::size_t>(j)] && w[j] > best) best = w[j], enter = j;
    if (enter < 0) break;
    passive[static_cast<std::size_t>(enter)] = 1;
    for (Eigen::Index inner = 0; inner < 3 * n; ++inner) {
      solvePassive(s);
      double alpha = 1.0;
      bool feasible_step = true;
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && s[j] <= 0.0) {
          feasible_step = false;
          const double denom = x[j] - s[j];
          if (denom > 0) alpha = std::min(alpha, x[j] / denom);
        }
      if (feasible_step) break;
      x += alpha * (s - x);
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && x[j] <= tol) passive[static_cast<std::size_t>(j)] = 0, x[j] = 0.0;
    }
    for (Eigen::Index j = 0; j < n; ++j) x[j] = passive[static_cast<std::size_t>(j)] ? std::max(0.0, s[j]) : 0.0;
  }
  return x;
}

BalancedForces balancedContactForces(const std::vector<WrenchContact>& contacts, int m, const Vec3& center, double scale) {
  BalancedForces out;
  if (contacts.empty()) {
    out.residual = std::numeric_limits<double>::infinity();
    return out;
  }
  const std::vector<Wrench> w = contactWrenches(contacts, m, center, scale);
  // Each contact's edges (frictionless: one) in order; every edge has unit normal force.
  std::vector<int> per(contacts.size());
  for (std::size_t i = 0; i < contacts.size(); ++i) per[i] = contactEdgeCount(contacts[i], m);
  const auto N = static_cast<Eigen::Index>(w.size());
  const double rho = 1.0, spread = 1e-3;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(7 + N, N);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(7 + N);
  for (Eigen::Index j = 0; j < N; ++j) {
    A.block<6, 1>(0, j) = w[static_cast<std::size_t>(j)];
    A(6, j) = rho;
    A(7 + j, j) = spread;
  }
  b[6] = rho;
  const Eigen::VectorXd x = nonNegativeLeastSquares(A, b);
  const double total = x.sum();
  if (!(total > 1e-12)) {
    out.residual = std::numeric_limits<double>::infinity();
    out.forces.assign(contacts.size(), Vec3::Zero());
    return out;
  }
  Wrench net = Wrench::Zero();
  out.min_share = std::numeric_limits<double>::infinity();
  Eigen::Index j = 0;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    Vec3 f = Vec3::Zero();
    double normal = 0.0;
    for (int k = 0; k < per[i]; ++k, ++j) {
      f += x[j] / total * w[static_cast<std::size_t>(j)].head<3>();
      net += x[j] / total * w[static_cast<std::size_t>(j)];
      normal += x[j] / total;
    }
    out.forces.push_back(f);
    out.min_share = std::min(out.min_share, normal);
  }
  out.residual = net.norm();
  return out;
}

}  // namespace eigengrasp
