#include "eigengrasp/reach/ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

const char* toString(IkResult::Status s) {
  switch (s) {
    case IkResult::Status::Solved: return "solved";
    case IkResult::Status::NotSolved: return "not_solved";
    case IkResult::Status::Stopped: return "stopped";
  }
  return "?";
}

namespace {
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Position error, then the rotation error as an axis-angle vector, both in the base frame.
Vec6 poseError(const Transform& T, const Transform& target) {
  Vec6 e;
  e.head<3>() = target.translation() - T.translation();
  const Eigen::AngleAxisd aa(target.linear() * T.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}
}  // namespace

std::pair<double, double> palmError(const ArmModel& arm, const Eigen::VectorXd& q, const Transform& T_base_palm) {
  KinematicData data = arm.tree().makeData();
  const Vec6 e = poseError(arm.T_base_palm(q, data), T_base_palm);
  return {e.head<3>().norm(), e.tail<3>().norm()};
}

IkResult solveIk(const ArmModel& arm, const Transform& target, const Eigen::VectorXd& seed, const IkOptions& o, const TerminationCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  const KinematicTree& tree = arm.tree();
  const int n = arm.armDofs();
  if (seed.size() != tree.numDofs() || !seed.allFinite())
    throw Error(ErrorCode::InvalidArgument, "ik", "the seed must have " + std::to_string(tree.numDofs()) + " finite values");
  if (!target.matrix().allFinite()) throw Error(ErrorCode::InvalidArgument, "ik", "the target pose is not finite");
  if (!(o.position_tolerance > 0) || !(o.angle_tolerance > 0) || o.max_iterations < 1 || o.max_restarts < 0 || o.solutions < 1 ||
      !(o.distinct >= 0))
    throw Error(ErrorCode::InvalidArgument, "ik", "tolerances, iterations and solutions must be positive, restarts not negative");
  const Eigen::VectorXd lo = tree.lowerLimits().head(n), hi = tree.upperLimits().head(n);
  KinematicData data = tree.makeData();
  std::mt19937 rng(o.seed);
  IkResult r;
  r.position_error = r.angle_error = std::numeric_limits<double>::infinity();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  StopReason stopped = StopReason::None;
  auto stopNow = [&] {
    if (stopped == StopReason::None) stopped = stop.why({r.iterations, static_cast<int>(r.solutions.size())});
    return stopped != StopReason::None;
  };
  auto errorAt = [&](const Eigen::VectorXd& q) {
    tree.forwardKinematics(q, data);
    return poseError(data.T_root_link[static_cast<std::size_t>(arm.palmLink())], target);
  };
  // One Levenberg–Marquardt descent from q: a step dq = Jᵀ(JJᵀ + λ²I)⁻¹e, projected into the limits, is
  // kept when it lowers |e| (then λ shrinks), else λ grows.
  auto descend = [&](Eigen::VectorXd q) -> std::pair<bool, Eigen::VectorXd> {
    double lambda = 0.05;
    Vec6 e = errorAt(q);
    double err = e.norm();
    for (int it = 0; it < o.max_iterations; ++it) {
      ++r.iterations;
      if (e.head<3>().norm() < o.position_tolerance && e.tail<3>().norm() < o.angle_tolerance) return {true, q};
      const Eigen::Matrix<double, 6, Eigen::Dynamic> J = tree.pointJacobian(q, data, arm.palmLink(), Vec3::Zero()).leftCols(n);
      Eigen::Matrix<double, 6, 6> A = J * J.transpose();
      A.diagonal().array() += lambda * lambda;
      Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
      const double step = dq.cwiseAbs().maxCoeff();
      if (step > 0.5) dq *= 0.5 / step;
      Eigen::VectorXd trial = q;
      trial.head(n) = (q.head(n) + dq).cwiseMax(lo).cwiseMin(hi);
      const Vec6 e2 = errorAt(trial);
      if (e2.norm() < err) {
        q = trial, e = e2, err = e2.norm();
        lambda = std::max(lambda * 0.5, 1e-4);
      } else {
        lambda *= 4.0;
        tree.forwardKinematics(q, data);  // the Jacobian is taken at q's data
        if (lambda > 1e3) break;          // stuck (a limit, a singularity): restart
      }
      if (stopNow()) break;
    }
    if (e.head<3>().norm() < r.position_error) r.position_error = e.head<3>().norm(), r.angle_error = e.tail<3>().norm();
    return {e.head<3>().norm() < o.position_tolerance && e.tail<3>().norm() < o.angle_tolerance, q};
  };
  Eigen::VectorXd start = seed;
  start.head(n) = seed.head(n).cwiseMax(lo).cwiseMin(hi);
  bool timed_out = false;
  for (int attempt = 0; attempt <= o.max_restarts; ++attempt) {
    if (attempt > 0) {
      if (stopNow()) {
        timed_out = true;
        break;
      }
      for (int i = 0; i < n; ++i) start[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
    }
    ++r.attempts;
    const auto descent = descend(start);  // (not a structured binding: clang 14 cannot capture one)
    if (!descent.first) continue;
    const Eigen::VectorXd& q = descent.second;
    const bool fresh = std::none_of(r.solutions.begin(), r.solutions.end(), [&](const Eigen::VectorXd& s) {
      return (s.head(n) - q.head(n)).cwiseAbs().maxCoeff() < o.distinct;
    });
    if (fresh) r.solutions.push_back(q);
    if (static_cast<int>(r.solutions.size()) >= o.solutions) break;
  }
  std::sort(r.solutions.begin(), r.solutions.end(), [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return (a.head(n) - seed.head(n)).norm() < (b.head(n) - seed.head(n)).norm();
  });
  r.seconds = elapsed();
  if (!r.solutions.empty()) {
    r.status = IkResult::Status::Solved;
    const Vec6 e = errorAt(r.solutions.front());
    r.position_error = e.head<3>().norm(), r.angle_error = e.tail<3>().norm();
    r.reason = std::to_string(r.solutions.size()) + " solution(s) after " + std::to_string(r.attempts) + " attempt(s)";
  } else {
    r.status = timed_out ? IkResult::Status::Stopped : IkResult::Status::NotSolved;
    r.reason = std::string(timed_out ? std::string("stopped (") + toString(stopped) + ")" : std::string("no solution")) + " after " + std::to_string(r.attempts) + " attempt(s); best position error " +
               std::to_string(r.position_error) + " m, angle " + std::to_string(r.angle_error) + " rad";
  }
  return r;
}

}  // namespace eigengrasp
