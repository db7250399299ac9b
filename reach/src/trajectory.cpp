#include "eigengrasp/reach/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/reach/reach_planner.hpp"

namespace eigengrasp {

const char* toString(PathSegment segment) {
  switch (segment) {
    case PathSegment::Preshape:
      return "preshape";
    case PathSegment::Reach:
      return "reach";
    case PathSegment::Approach:
      return "approach";
    case PathSegment::Close:
      return "close";
    case PathSegment::Squeeze:
      return "squeeze";
  }
  return "unknown";
}

namespace {

// A clamped cubic spline (zero velocity at both ends) through knots P (columns) at interval lengths h:
// the second derivatives M (columns), by the tridiagonal (Thomas) solve, all joints at once.
Eigen::MatrixXd secondDerivatives(const Eigen::MatrixXd& P, const std::vector<double>& h) {
  const int m = static_cast<int>(h.size());  // intervals; knots 0..m
  const int n = static_cast<int>(P.rows());
  std::vector<double> a(m + 1, 0.0), b(m + 1, 0.0), c(m + 1, 0.0);
  Eigen::MatrixXd d(n, m + 1);
  for (int i = 0; i <= m; ++i) {
    const double hl = i > 0 ? h[i - 1] : 0.0, hr = i < m ? h[i] : 0.0;
    a[i] = hl, b[i] = 2.0 * (hl + hr), c[i] = hr;
    const Eigen::VectorXd sr =
        i < m ? Eigen::VectorXd((P.col(i + 1) - P.col(i)) / hr) : Eigen::VectorXd::Zero(n);  // end slope 0
    const Eigen::VectorXd sl = i > 0 ? Eigen::VectorXd((P.col(i) - P.col(i - 1)) / hl) : Eigen::VectorXd::Zero(n);
    d.col(i) = 6.0 * (sr - sl);
  }
  for (int i = 1; i <= m; ++i) {
    const double w = a[i] / b[i - 1];
    b[i] -= w * c[i - 1];
    d.col(i) -= w * d.col(i - 1);
  }
  Eigen::MatrixXd M(n, m + 1);
  M.col(m) = d.col(m) / b[m];
  for (int i = m - 1; i >= 0; --i) M.col(i) = (d.col(i) - c[i] * M.col(i + 1)) / b[i];
  return M;
}

struct Piece {  // one interval of the spline
  double h;
  Eigen::VectorXd y0, y1, M0, M1;
  Eigen::VectorXd position(double s) const {  // s ∈ [0, h] from the interval's start
    const double u = h - s;
    return M0 * (u * u * u / (6 * h)) + M1 * (s * s * s / (6 * h)) + (y0 / h - M0 * h / 6) * u +
           (y1 / h - M1 * h / 6) * s;
  }
  Eigen::VectorXd velocity(double s) const {
    const double u = h - s;
    return -M0 * (u * u / (2 * h)) + M1 * (s * s / (2 * h)) + (y1 - y0) / h - (M1 - M0) * h / 6;
  }
  Eigen::VectorXd acceleration(double s) const { return M0 * ((h - s) / h) + M1 * (s / h); }
  // The largest |velocity| / limit on the interval: the ends, and per joint where the acceleration crosses 0.
  double velocityRatio(const Eigen::VectorXd& vlim) const {
    double r = std::max((velocity(0).cwiseAbs().array() / vlim.array()).maxCoeff(),
                        (velocity(h).cwiseAbs().array() / vlim.array()).maxCoeff());
    for (int j = 0; j < M0.size(); ++j) {
      if ((M0[j] > 0) == (M1[j] > 0) || M0[j] == M1[j]) continue;
      const double s = h * M0[j] / (M0[j] - M1[j]);
      r = std::max(r, std::abs(velocity(s)[j]) / vlim[j]);
    }
    return r;
  }
  double accelerationRatio(const Eigen::VectorXd& alim) const {
    return std::max((M0.cwiseAbs().array() / alim.array()).maxCoeff(),
                    (M1.cwiseAbs().array() / alim.array()).maxCoeff());
  }
};

// One interval between two knots of the run as the spline runs it: one cubic piece, or two where a
// free knot was added inside it (the first and the last interval).
struct Segment {
  std::vector<Piece> parts;
  double velocityRatio(const Eigen::VectorXd& vlim) const {
    double r = 0.0;
    for (const Piece& p : parts) r = std::max(r, p.velocityRatio(vlim));
    return r;
  }
  double accelerationRatio(const Eigen::VectorXd& alim) const {
    double r = 0.0;
    for (const Piece& p : parts) r = std::max(r, p.accelerationRatio(alim));
    return r;
  }
};

// The spline through knots P (columns) at interval lengths h, at rest at both ends with zero
// acceleration there too (so a run starts and ends without a step in acceleration): one free knot is
// added inside the first interval and one inside the last (at a third and two thirds of a lone
// interval), their positions chosen, per joint, so that the end accelerations vanish. The conditions are
// linear in the knots, so the free knots follow by superposition from three solves; on a straight run
// they lie on its line. Falls back to the plain clamped spline if the 2 × 2 system is singular.
std::vector<Segment> segments(const Eigen::MatrixXd& P, const std::vector<double>& h) {
  const int m = static_cast<int>(h.size());
  const Eigen::Index n = P.rows();
  std::vector<double> hh;
  std::vector<int> owner;  // per refined interval: the interval of h it belongs to
  Eigen::MatrixXd Y;
  int ia = 0, ib = 0;  // the free knots' columns in Y
  if (m == 1) {
    hh = {h[0] / 3, h[0] / 3, h[0] / 3}, owner = {0, 0, 0};
    Y = Eigen::MatrixXd::Zero(n, 4);
    Y.col(0) = P.col(0), Y.col(3) = P.col(1);
    ia = 1, ib = 2;
  } else {
    hh.push_back(0.5 * h[0]), hh.push_back(0.5 * h[0]), owner = {0, 0};
    for (int i = 1; i + 1 < m; ++i) hh.push_back(h[static_cast<std::size_t>(i)]), owner.push_back(i);
    hh.push_back(0.5 * h[static_cast<std::size_t>(m - 1)]), hh.push_back(0.5 * h[static_cast<std::size_t>(m - 1)]),
        owner.push_back(m - 1), owner.push_back(m - 1);
    Y = Eigen::MatrixXd::Zero(n, m + 3);
    Y.col(0) = P.col(0);
    for (int k = 1; k < m; ++k) Y.col(k + 1) = P.col(k);
    Y.col(m + 2) = P.col(m);
    ia = 1, ib = m + 1;
  }
  const Eigen::Index last = Y.cols() - 1;
  const Eigen::MatrixXd M0 = secondDerivatives(Y, hh);               // the free knots at 0
  Eigen::MatrixXd Ea = Eigen::MatrixXd::Zero(1, Y.cols()), Eb = Ea;  // a unit free knot: the same for every joint
  Ea(0, ia) = 1.0, Eb(0, ib) = 1.0;
  const Eigen::MatrixXd Ma = secondDerivatives(Ea, hh), Mb = secondDerivatives(Eb, hh);
  Eigen::Matrix2d A;
  A << Ma(0, 0), Mb(0, 0), Ma(0, last), Mb(0, last);
  if (std::abs(A.determinant()) > 1e-12 * A.cwiseAbs().maxCoeff() * A.cwiseAbs().maxCoeff()) {
    const Eigen::Matrix2d Ai = A.inverse();
    for (Eigen::Index j = 0; j < n; ++j) {
      const Eigen::Vector2d y = -Ai * Eigen::Vector2d(M0(j, 0), M0(j, last));
      Y(j, ia) = y[0], Y(j, ib) = y[1];
    }
  } else {  // the plain clamped spline: the free knots on the straight segments
    Y.col(ia) =
        m == 1 ? Eigen::VectorXd(P.col(0) + (P.col(1) - P.col(0)) / 3.0) : Eigen::VectorXd(0.5 * (P.col(0) + P.col(1)));
    Y.col(ib) = m == 1 ? Eigen::VectorXd(P.col(0) + 2.0 * (P.col(1) - P.col(0)) / 3.0)
                       : Eigen::VectorXd(0.5 * (P.col(m - 1) + P.col(m)));
  }
  const Eigen::MatrixXd M = secondDerivatives(Y, hh);
  std::vector<Segment> out(static_cast<std::size_t>(m));
  for (std::size_t i = 0; i < hh.size(); ++i)
    out[static_cast<std::size_t>(owner[i])].parts.push_back(
        {hh[i], Y.col(static_cast<Eigen::Index>(i)), Y.col(static_cast<Eigen::Index>(i) + 1),
         M.col(static_cast<Eigen::Index>(i)), M.col(static_cast<Eigen::Index>(i) + 1)});
  return out;
}

struct TimedRun {
  Eigen::MatrixXd P;        // knots
  std::vector<double> h;    // interval lengths, s
  std::vector<bool> given;  // per knot: a waypoint (not one inserted on a straight segment)
  double deviation = 0.0;
};

// Times one run (knots at rest at both ends) under the limits, with extra knots where the spline strays
// from the straight segments.
TimedRun timeRun(Eigen::MatrixXd P, const Eigen::VectorXd& vlim, const Eigen::VectorXd& alim, const TimingOptions& o) {
  TimedRun run;
  run.given.assign(static_cast<std::size_t>(P.cols()), true);
  for (int round = 0;; ++round) {
    const int m = static_cast<int>(P.cols()) - 1;
    std::vector<double> h(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i) {  // a start: each interval at its slowest joint's full speed (then stretched)
      const Eigen::ArrayXd dq = (P.col(i + 1) - P.col(i)).cwiseAbs().array();
      h[static_cast<std::size_t>(i)] = std::max((dq / vlim.array()).maxCoeff(), 1e-3);
    }
    std::vector<Segment> sp;
    for (int it = 0; it < o.max_iterations; ++it) {  // stretch the intervals that break a limit
      sp = segments(P, h);
      bool ok = true;
      for (int i = 0; i < m; ++i) {
        const double k = std::max(sp[static_cast<std::size_t>(i)].velocityRatio(vlim),
                                  std::sqrt(sp[static_cast<std::size_t>(i)].accelerationRatio(alim)));
        if (k > 1.0 + 1e-9) ok = false, h[static_cast<std::size_t>(i)] *= std::min(1.0 + 0.5 * (k - 1.0) + 1e-3, 2.0);
      }
      if (ok) break;
    }
    // Whatever is left, a uniform stretch removes exactly: speeds scale by 1/k, accelerations by 1/k².
    sp = segments(P, h);
    double k = 1.0;
    for (const Segment& p : sp) k = std::max({k, p.velocityRatio(vlim), std::sqrt(p.accelerationRatio(alim))});
    if (k > 1.0) {
      for (double& x : h) x *= k * (1.0 + 1e-9);
      sp = segments(P, h);
    }
    // How far the spline strays from the straight segments; where too far, a knot halfway along.
    std::vector<int> split;
    run.deviation = 0.0;
    for (int i = 0; i < m; ++i) {
      double dev = 0.0;
      // The distance from the straight segment between the run's knots (not from a point moving along
      // it at constant speed), over each part of the interval.
      const Eigen::VectorXd y0 = P.col(i), d = P.col(i + 1) - P.col(i);
      const double dd = d.squaredNorm();
      for (const Piece& p : sp[static_cast<std::size_t>(i)].parts)
        for (int s = 0; s <= 16; ++s) {
          const Eigen::VectorXd x = p.position(s / 16.0 * p.h);
          const double lambda = dd > 0 ? std::clamp((x - y0).dot(d) / dd, 0.0, 1.0) : 0.0;
          dev = std::max(dev, (x - (y0 + lambda * d)).cwiseAbs().maxCoeff());
        }
      run.deviation = std::max(run.deviation, dev);
      if (dev > o.max_deviation) split.push_back(i);
    }
    if (split.empty() || round >= 8) {
      run.P = std::move(P);
      run.h = std::move(h);
      return run;
    }
    Eigen::MatrixXd Q(P.rows(), P.cols() + static_cast<Eigen::Index>(split.size()));
    std::vector<bool> given;
    int q = 0;
    for (int i = 0; i <= m; ++i) {
      Q.col(q++) = P.col(i);
      given.push_back(run.given[static_cast<std::size_t>(i)]);
      if (std::find(split.begin(), split.end(), i) != split.end())
        Q.col(q++) = 0.5 * (P.col(i) + P.col(i + 1)), given.push_back(false);
    }
    P = std::move(Q);
    run.given = std::move(given);
  }
}

}  // namespace

TimedTrajectory timeParameterize(const ArmModel& arm, const std::vector<Waypoint>& path, const TimingOptions& o) {
  const int n = arm.tree().numDofs();
  if (path.empty()) throw Error(ErrorCode::InvalidArgument, "trajectory", "no waypoints to time");
  for (const auto& w : path)
    if (w.q.size() != n || !w.q.allFinite())
      throw Error(ErrorCode::InvalidArgument, "trajectory",
                  "a waypoint must have " + std::to_string(n) + " finite values");
  if (!(o.velocity_scale > 0 && o.velocity_scale <= 1) || !(o.acceleration_scale > 0 && o.acceleration_scale <= 1) ||
      !(o.max_deviation > 0) || o.max_iterations < 1 || o.max_iterations > 100000)
    throw Error(ErrorCode::InvalidArgument, "trajectory",
                "velocity and acceleration scales must be in (0, 1], the deviation > 0, iterations in [1, 100000]");
  const Eigen::VectorXd vlim = arm.velocityLimits() * o.velocity_scale,
                        alim = arm.accelerationLimits() * o.acceleration_scale;

  TimedTrajectory out;
  const int na = arm.armDofs();
  for (int d = 0; d < n; ++d) (d < na ? out.arm : out.hand).joint_names.push_back(arm.tree().dofName(d));
  auto emit = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& a, double t,
                  PathSegment segment) {
    out.arm.points.push_back({q.head(na), v.head(na), a.head(na), t});
    out.hand.points.push_back({q.tail(n - na), v.tail(n - na), a.tail(n - na), t});
    out.segments.push_back(segment);
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  emit(path.front().q, zero, zero, 0.0, path.front().segment);
  out.waypoint_times.assign(path.size(), 0.0);
  double t = 0.0;
  Eigen::VectorXd last = path.front().q;
  // Runs of one segment, each from where the last ended (at rest there).
  for (std::size_t k = 1; k < path.size();) {
    const PathSegment segment = path[k].segment;
    std::vector<Eigen::VectorXd> knots{last};
    std::vector<std::size_t> knot_of;  // per waypoint of the run: its knot
    const std::size_t first = k;
    for (; k < path.size() && path[k].segment == segment; ++k) {
      if ((path[k].q - knots.back()).cwiseAbs().maxCoeff() > 1e-12) knots.push_back(path[k].q);
      knot_of.push_back(knots.size() - 1);
    }
    if (knots.size() < 2) {
      for (std::size_t i = first; i < k; ++i) out.waypoint_times[i] = t;
      continue;
    }
    Eigen::MatrixXd P(n, static_cast<Eigen::Index>(knots.size()));
    for (std::size_t i = 0; i < knots.size(); ++i) P.col(static_cast<Eigen::Index>(i)) = knots[i];
    const TimedRun run = timeRun(std::move(P), vlim, alim, o);
    out.max_deviation = std::max(out.max_deviation, run.deviation);
    const std::vector<Segment> sp = segments(run.P, run.h);
    std::vector<double> given_times{t};  // the run's given knots' times, in order
    for (std::size_t i = 0; i < sp.size(); ++i) {
      for (std::size_t k = 0; k < sp[i].parts.size(); ++k) {
        const Piece& p = sp[i].parts[k];
        t += p.h;
        const bool end = i + 1 == sp.size() && k + 1 == sp[i].parts.size();  // at rest, with zero acceleration
        emit(p.y1, end ? zero : p.velocity(p.h), end ? zero : p.acceleration(p.h), t, segment);
      }
      if (run.given[i + 1]) given_times.push_back(t);
    }
    for (std::size_t i = first; i < k; ++i) out.waypoint_times[i] = given_times[knot_of[i - first]];
    last = run.P.col(run.P.cols() - 1);
  }
  out.duration = t;
  return out;
}

std::pair<double, double> limitRatios(const ArmModel& arm, const TimedTrajectory& tr, const TimingOptions& o,
                                      int samples) {
  const Eigen::VectorXd vlim = arm.velocityLimits() * o.velocity_scale,
                        alim = arm.accelerationLimits() * o.acceleration_scale;
  const int n = arm.tree().numDofs();
  double rv = 0.0, ra = 0.0;
  auto full = [&](std::size_t i, auto member) {
    Eigen::VectorXd x(n);
    x << tr.arm.points[i].*member, tr.hand.points[i].*member;
    return x;
  };
  for (std::size_t i = 0; i + 1 < tr.arm.points.size(); ++i) {
    // The cubic Hermite between the knots' positions and velocities (what the spline is on the interval).
    const double h = tr.arm.points[i + 1].time_from_start - tr.arm.points[i].time_from_start;
    if (!(h > 0)) return {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    const Eigen::VectorXd p0 = full(i, &TrajectoryPoint::positions), p1 = full(i + 1, &TrajectoryPoint::positions);
    const Eigen::VectorXd v0 = full(i, &TrajectoryPoint::velocities), v1 = full(i + 1, &TrajectoryPoint::velocities);
    for (int s = 0; s <= samples; ++s) {
      const double u = static_cast<double>(s) / samples;
      const Eigen::VectorXd v = p0 * ((6 * u * u - 6 * u) / h) + v0 * (3 * u * u - 4 * u + 1) +
                                p1 * ((-6 * u * u + 6 * u) / h) + v1 * (3 * u * u - 2 * u);
      const Eigen::VectorXd a = p0 * ((12 * u - 6) / (h * h)) + v0 * ((6 * u - 4) / h) +
                                p1 * ((-12 * u + 6) / (h * h)) + v1 * ((6 * u - 2) / h);
      rv = std::max(rv, (v.cwiseAbs().array() / vlim.array()).maxCoeff());
      ra = std::max(ra, (a.cwiseAbs().array() / alim.array()).maxCoeff());
    }
  }
  return {rv, ra};
}

}  // namespace eigengrasp
