#pragma once
// Plane geometry for perception's translation units (private): convex hulls of points on a plane, and a
// circle through a hull's vertices.
#include <Eigen/Core>
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <limits>
#include <vector>

namespace eigengrasp::detail {

// Andrew's monotone chain: the convex hull, counter-clockwise.
inline std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> p) {
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  // Many points (a table's inliers): those well inside the octagon of the extreme points in eight
  // directions cannot be hull vertices, and are dropped before the sort (Akl and Toussaint). A point
  // within a hair of the octagon's edges stays, so rounding never drops a vertex.
  if (p.size() > 64) {
    std::array<std::size_t, 8> extreme{};
    std::array<double, 8> best;
    best.fill(-std::numeric_limits<double>::infinity());
    constexpr double r = 0.70710678118654752;
    const std::array<Eigen::Vector2d, 8> dir{Eigen::Vector2d(1, 0), Eigen::Vector2d(r, r),   Eigen::Vector2d(0, 1),  Eigen::Vector2d(-r, r),
                                             Eigen::Vector2d(-1, 0), Eigen::Vector2d(-r, -r), Eigen::Vector2d(0, -1), Eigen::Vector2d(r, -r)};
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t k = 0; k < 8; ++k)
        if (const double v = p[i].dot(dir[k]); v > best[k]) best[k] = v, extreme[k] = i;
    std::vector<Eigen::Vector2d> octagon;
    for (std::size_t k = 0; k < 8; ++k)
      if (octagon.empty() || p[extreme[k]] != octagon.back()) octagon.push_back(p[extreme[k]]);
    while (octagon.size() > 1 && octagon.front() == octagon.back()) octagon.pop_back();
    if (octagon.size() >= 3) {
      const double span = std::max(best[0] + best[4], best[2] + best[6]);  // the points' extent in x or y
      const double hair = 1e-9 * span * span;
      std::erase_if(p, [&](const Eigen::Vector2d& q) {
        for (std::size_t k = 0; k < octagon.size(); ++k)
          if (cross(octagon[k], octagon[(k + 1) % octagon.size()], q) <= hair) return false;
        return true;
      });
    }
  }
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}
inline bool insideConvex(const std::vector<Eigen::Vector2d>& h, const Eigen::Vector2d& q) {
  if (h.size() < 3) return true;  // a degenerate outline does not exclude anything
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % h.size()];
    if ((b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x()) < 0) return false;
  }
  return true;
}

// Whether q lies inside a counter-clockwise convex outline at least `margin` in from each edge (false
// for a degenerate outline).
inline bool insideBy(const std::vector<Eigen::Vector2d>& h, const Eigen::Vector2d& q, double margin) {
  if (h.size() < 3) return false;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d d = h[(i + 1) % h.size()] - h[i];
    if ((d.x() * (q.y() - h[i].y()) - d.y() * (q.x() - h[i].x())) / d.norm() <= margin) return false;
  }
  return true;
}

// The circle nearest the points in the algebraic sense (Kasa: x² + y² + D x + E y + F = 0 by least
// squares): its centre, or the points' mean when they do not pin one (fewer than 3, or collinear).
inline Eigen::Vector2d circleCentre(const std::vector<Eigen::Vector2d>& p) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : p) mean += q;
  if (p.empty()) return mean;
  mean /= static_cast<double>(p.size());
  if (p.size() < 3) return mean;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(p.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d q = p[i] - mean;  // centred, for the conditioning
    A.row(static_cast<Eigen::Index>(i)) << q.x(), q.y(), 1.0;
    b(static_cast<Eigen::Index>(i)) = -q.squaredNorm();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 3) return mean;
  const Eigen::Vector3d x = qr.solve(b);
  return mean - 0.5 * x.head<2>();
}

}  // namespace eigengrasp::detail
