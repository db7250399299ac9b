#include "eigengrasp/perception/symmetry.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <optional>
#include <unordered_map>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/scene.hpp"

namespace eigengrasp {

namespace {
// Distance from a point to the model's surface, capped (a far point is as bad as the cap says).
using SurfaceDistance = std::function<double(const Vec3&)>;

void validate(const SymmetryOptions& o) {
  if (!(o.mean_tolerance > 0.0 && o.outlier_distance > 0.0 && o.outlier_share >= 0.0 && o.outlier_share < 1.0 && o.samples >= 10 && o.samples <= 100000))
    throw Error(ErrorCode::InvalidArgument, "symmetry", "options out of range (tolerances > 0, outlier_share in [0, 1), samples in [10, 100000])");
}

// Does turning the samples by R about c leave them on the surface? Stops at the first sign it does not.
bool isSymmetry(const std::vector<Vec3>& samples, const Vec3& c, const Mat3& R, const SurfaceDistance& distance, const SymmetryOptions& o) {
  const std::size_t n = samples.size();
  const std::size_t max_out = static_cast<std::size_t>(o.outlier_share * static_cast<double>(n));
  std::size_t out = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = distance(c + R * (samples[i] - c));
    sum += d;
    if (d > o.outlier_distance && ++out > max_out) return false;
    // The mean cannot come back under the tolerance: even were every remaining point exact.
    if (sum > o.mean_tolerance * static_cast<double>(n) + o.outlier_distance * static_cast<double>(max_out)) return false;
  }
  return sum <= o.mean_tolerance * static_cast<double>(n);
}

Mat3 turn(const Vec3& axis, double angle) { return Eigen::AngleAxisd(angle, axis).toRotationMatrix(); }

// Turns of the model about axes, tested against its surface.
struct Tester {
  std::vector<Vec3> samples;  // the test points
  std::vector<Vec3> few;      // 200 of them, for fitting
  const SurfaceDistance& distance;
  const SymmetryOptions& o;

  // The mean distance of points turned by `angle` about the axis through c to the surface.
  double mean(const std::vector<Vec3>& pts, const Vec3& c, const Vec3& axis, double angle) const {
    const Mat3 R = turn(axis, angle);
    double sum = 0.0;
    for (const Vec3& p : pts) sum += distance(c + R * (p - c));
    return sum / static_cast<double>(pts.size());
  }
  // The axis's point (across it) and, with `tilt`, its direction that bring the turned surface closest to
  // itself: a pattern search from 1 mm (and 1°) down to 0.06 mm (0.06°). The centroid and the principal
  // axes of a real scan are off by a millimetre or a degree (a missing base, a label's relief), and a
  // turn's error grows with them.
  void fit(Vec3& c, Vec3& axis, double angle, bool tilt) const {
    double best = mean(few, c, axis, angle);
    for (double step = 1.0; step >= 0.06; step /= 2.0) {
      bool better = true;
      for (int round = 0; better && round < 8; ++round) {
        better = false;
        const Vec3 u = axis.unitOrthogonal(), v = axis.cross(u);
        for (int k = tilt ? 0 : 4; k < 8; ++k) {
          const double sign = k % 2 ? -1.0 : 1.0;
          Vec3 a = axis, q = c;
          if (k < 4) a = (axis + sign * std::tan(step * M_PI / 180.0) * (k < 2 ? u : v)).normalized();
          else q = c + sign * 1e-3 * step * (k < 6 ? u : v);
          const double e = mean(few, q, a, angle);
          if (e < best - 1e-7) best = e, axis = a, c = q, better = true;
        }
      }
    }
  }
  // Is the turn about the axis through (a point fitted near) c a symmetry? A turn far from one is
  // refused on the few points, before any fitting.
  bool test(Vec3& c, const Vec3& axis, double angle) const {
    if (mean(few, c, axis, angle) > 2.0 * o.mean_tolerance) return false;
    Vec3 a = axis, q = c;
    fit(q, a, angle, false);
    if (!isSymmetry(samples, q, turn(a, angle), distance, o)) return false;
    c = q;
    return true;
  }
};

ModelSymmetry detect(const std::vector<Vec3>& all, const SurfaceDistance& distance, const SymmetryOptions& o) {
  ModelSymmetry s;
  if (all.size() < 10) return s;
  // Evenly spread test points (the given ones are in no particular order: a stride over them).
  Tester t{{}, {}, distance, o};
  const std::size_t stride = std::max<std::size_t>(1, all.size() / static_cast<std::size_t>(o.samples));
  for (std::size_t i = 0; i < all.size(); i += stride) t.samples.push_back(all[i]);
  for (std::size_t i = 0; i < t.samples.size(); i += std::max<std::size_t>(1, t.samples.size() / 200)) t.few.push_back(t.samples[i]);
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : all) c += p;
  c /= static_cast<double>(all.size());
  Mat3 C = Mat3::Zero();
  for (const Vec3& p : all) C += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> es(C);
  std::vector<Vec3> candidates;
  for (const Vec3& a : {Vec3(es.eigenvectors().col(2)), Vec3(es.eigenvectors().col(1)), Vec3(es.eigenvectors().col(0)), Vec3(Vec3::UnitZ()),
                        Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY())}) {
    bool seen = false;
    for (const Vec3& b : candidates) seen = seen || std::abs(a.dot(b)) > 0.995;
    if (!seen) candidates.push_back(a.normalized());
  }
  std::vector<Mat3> generators;
  // A surface of revolution: a small turn fits; its axis is fitted (tilt and offset, on a larger turn),
  // then turns no order up to 6 has among its own must fit too.
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    Vec3 a = candidates[i], q = c;
    if (!t.test(q, a, 25.0 * M_PI / 180.0)) {
      // Nearly a surface of revolution: its axis fitted, at least 85 % of the surface turns onto itself.
      if (s.near_axis || t.mean(t.few, q, a, 25.0 * M_PI / 180.0) > 2.0 * o.mean_tolerance) continue;
      t.fit(q, a, 110.0 * M_PI / 180.0, true);
      const Mat3 R = turn(a, 110.0 * M_PI / 180.0);
      std::size_t on = 0;
      for (const Vec3& x : t.few) on += distance(q + R * (x - q)) <= o.outlier_distance;
      if (on >= 0.85 * static_cast<double>(t.few.size())) s.near_axis = SymmetryAxis{a, q - (q - c).dot(a) * a, 0};
      continue;
    }
    t.fit(q, a, 110.0 * M_PI / 180.0, true);
    bool continuous = true;
    for (double deg : {65.0, 110.0, 160.0}) continuous = continuous && isSymmetry(t.samples, q, turn(a, deg * M_PI / 180.0), distance, o);
    if (!continuous) continue;
    s.axes.push_back({a, q - (q - c).dot(a) * a, 0});  // the axis's point nearest the centroid
    s.near_axis.reset();
    // Across it, a second surface of revolution (a sphere), or a half turn that flips its axis (one is
    // enough: the others are it and a turn about the axis).
    for (std::size_t j = 0; j < candidates.size() && generators.empty(); ++j) {
      const Vec3 across = candidates[j] - candidates[j].dot(a) * a;
      if (j == i || across.norm() < 0.9) continue;
      Vec3 p = s.axes.front().point;
      if (t.test(p, across.normalized(), 65.0 * M_PI / 180.0) && t.test(p, across.normalized(), 160.0 * M_PI / 180.0)) {
        s.axes.push_back({across.normalized(), p, 0});
        s.spherical = true;
        return s;
      }
      p = s.axes.front().point;
      if (t.test(p, across.normalized(), M_PI)) {
        s.axes.push_back({across.normalized(), p, 2});
        generators.push_back(turn(across.normalized(), M_PI));
      }
    }
    break;
  }
  // Finitely many turns. The highest order an axis has (6 implies 3 and 2, 4 implies 2).
  auto orderOf = [&](const Vec3& a, Vec3& p) {
    for (int n : {6, 4, 3, 2})
      if (t.test(p, a, 2.0 * M_PI / n)) return n;
    return 0;
  };
  // An axis found is fitted (direction and point), so that the group's turns are the surface's own.
  auto add = [&](Vec3 a, Vec3 p, int order) {
    t.fit(p, a, 2.0 * M_PI / order, true);
    for (const SymmetryAxis& x : s.axes)
      if (std::abs(x.axis.dot(a)) > 0.995) return;
    s.axes.push_back({a, p, order});
    generators.push_back(turn(a, 2.0 * M_PI / order));
  };
  if (s.axes.empty())
    for (const Vec3& a : candidates) {
      Vec3 p = c;
      if (const int order = orderOf(a, p)) add(a, p, order);
    }
  // Across the first axis found, the half turns of a dihedral group (a box's, a square prism's): where
  // the principal axes are degenerate (a cube, a square prism) they need not lie on a candidate, so the
  // directions across the axis are scanned every 3° for the best half turn, which is then tested.
  if (!s.axes.empty() && s.axes.front().order > 0) {
    const Vec3 A = s.axes.front().axis, u = A.unitOrthogonal(), v = A.cross(u);
    double best = std::numeric_limits<double>::infinity();
    Vec3 across = u;
    for (int k = 0; k < 60; ++k) {
      const Vec3 b = std::cos(k * M_PI / 60.0) * u + std::sin(k * M_PI / 60.0) * v;
      const double e = t.mean(t.few, s.axes.front().point, b, M_PI);
      if (e < best) best = e, across = b;
    }
    Vec3 p = s.axes.front().point;
    if (const int order = orderOf(across, p)) add(across, p, order);
  }
  if (!s.axes.empty()) s.near_axis.reset();  // a symmetric shape's turns are known
  // The finite part of the group: what the generators make, closed under composition.
  auto known = [&](const Mat3& R) {
    for (const Mat3& Q : s.rotations)
      if ((Q - R).norm() < 0.05) return true;
    return false;
  };
  for (std::size_t i = 0; i < s.rotations.size() && s.rotations.size() < 24; ++i)
    for (const Mat3& g : generators) {
      const Mat3 R = g * s.rotations[i];
      if (!known(R) && s.rotations.size() < 24) s.rotations.push_back(R);
    }
  return s;
}

// Nearest-point distances on a hash grid of the points (cells of the outlier distance: a query looks at
// its 27 neighbouring cells, so distances beyond one cell are capped there).
class PointGrid {
public:
  PointGrid(const std::vector<Vec3>& pts, double cell) : pts_(pts), cell_(cell) {
    for (std::size_t i = 0; i < pts.size(); ++i) cells_[key(index(pts[i]))].push_back(static_cast<int>(i));
  }
  double distance(const Vec3& q) const {
    const Eigen::Vector3i k = index(q);
    double best = cell_;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(k + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (int i : it->second) best = std::min(best, (pts_[static_cast<std::size_t>(i)] - q).norm());
        }
    return best;
  }

private:
  Eigen::Vector3i index(const Vec3& p) const { return (p / cell_).array().floor().cast<int>(); }
  static std::int64_t key(const Eigen::Vector3i& k) {
    return (static_cast<std::int64_t>(k.x()) * 73856093) ^ (static_cast<std::int64_t>(k.y()) * 19349663) ^ (static_cast<std::int64_t>(k.z()) * 83492791);
  }
  const std::vector<Vec3>& pts_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};
}  // namespace

const char* toString(SymmetryKind kind) {
  switch (kind) {
    case SymmetryKind::None: return "none";
    case SymmetryKind::Discrete: return "discrete";
    case SymmetryKind::Continuous: return "continuous";
    case SymmetryKind::Spherical: return "spherical";
  }
  return "?";
}

SymmetryKind ModelSymmetry::kind() const {
  if (spherical) return SymmetryKind::Spherical;
  if (continuousAxis()) return SymmetryKind::Continuous;
  return axes.empty() ? SymmetryKind::None : SymmetryKind::Discrete;
}

const SymmetryAxis* ModelSymmetry::continuousAxis() const {
  for (const SymmetryAxis& a : axes)
    if (a.order == 0) return &a;
  return nullptr;
}

std::string ModelSymmetry::describe() const {
  if (axes.empty()) return "none";
  if (spherical) return "spherical";
  std::string out;
  char buf[128];
  const SymmetryAxis* ca = continuousAxis();
  for (const SymmetryAxis& a : axes) {
    if (ca && a.order != 0) continue;
    if (a.order == 0)
      std::snprintf(buf, sizeof buf, "continuous about (%.3f, %.3f, %.3f)%s%s", a.axis.x(), a.axis.y(), a.axis.z(), rotations.size() > 1 ? " and a half turn" : "",
                    open_in_view ? " (in this view: the feature that breaks it is hidden)" : "");
    else
      std::snprintf(buf, sizeof buf, "order %d about (%.3f, %.3f, %.3f)", a.order, a.axis.x(), a.axis.y(), a.axis.z());
    out += (out.empty() ? "" : "; ") + std::string(buf);
  }
  // Discrete axes the view left open: near-symmetries (localizeCloud), not the model's own.
  if (open_in_view && !ca) out += " (in this view: near-symmetries, what breaks them is hidden)";
  if (ca && axis_open > 0.0) {
    std::snprintf(buf, sizeof buf, " (in this view: its axis within %.0f°)", axis_open * 180.0 / M_PI);
    out += buf;
  }
  return out;
}

ModelSymmetry detectSymmetry(const Mesh& mesh, const SymmetryOptions& options) {
  if (mesh.empty()) throw Error(ErrorCode::InvalidArgument, "symmetry", "an empty mesh");
  validate(options);
  Scene scene;
  const int body = scene.addBody(std::shared_ptr<const Mesh>(std::shared_ptr<const Mesh>{}, &mesh));  // lives no longer than the mesh
  const double cap = 2.0 * options.outlier_distance;
  const PointCloud samples = sampleSurface(mesh, std::sqrt(mesh.area() / (4.0 * options.samples)));
  return detect(samples.points, [&](const Vec3& p) { return std::min(cap, scene.closestPoint(p, body, cap).distance); }, options);
}

ModelSymmetry detectSymmetry(const PointCloud& model, const SymmetryOptions& options) {
  if (model.empty()) throw Error(ErrorCode::InvalidArgument, "symmetry", "an empty point model");
  validate(options);
  const PointGrid grid(model.points, options.outlier_distance);
  return detect(model.points, [&](const Vec3& p) { return grid.distance(p); }, options);
}

double rotationErrorUpToSymmetry(const ModelSymmetry& s, const Mat3& R_a, const Mat3& R_b) {
  if (s.spherical) return 0.0;
  double best = M_PI;
  const SymmetryAxis* ca = s.continuousAxis();
  for (const Mat3& S : s.rotations) {
    const Mat3 Rb = R_b * S;
    const double e = ca ? std::acos(std::clamp((R_a * ca->axis).dot(Rb * ca->axis), -1.0, 1.0)) : Eigen::AngleAxisd(R_a.transpose() * Rb).angle();
    best = std::min(best, e);
  }
  return ca ? std::max(0.0, best - s.axis_open) : best;
}

}  // namespace eigengrasp
