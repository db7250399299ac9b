#pragma once
/// \file ik.hpp
/// Inverse kinematics of the palm: damped least squares (Levenberg–Marquardt on the 6-D pose error,
/// with the damping adapted to progress), inside the joint limits, from a seed and then from random
/// restarts, under a time budget. Only the arm's joints move; the hand keeps the seed's posture.
#include <string>
#include <vector>

#include "eigengrasp/reach/arm_model.hpp"

namespace eigengrasp {

struct IkOptions {
  double position_tolerance = 2e-4;  ///< m
  double angle_tolerance = 1e-3;     ///< rad
  int max_iterations = 100;          ///< per attempt
  int max_restarts = 50;             ///< random starts after the seed
  double time_budget = 0.05;         ///< s, all attempts together
  int solutions = 1;                 ///< stop after this many distinct solutions
  double distinct = 0.1;             ///< rad: solutions closer than this (max over joints) are one
  unsigned seed = 1;                 ///< the restarts' random generator
};

struct IkResult {
  enum class Status { Solved, NotSolved, Timeout };
  Status status = Status::NotSolved;
  std::string reason;
  std::vector<Eigen::VectorXd> solutions;  ///< full tree configurations, closest to the seed first
  double position_error = 0.0;             ///< m, of the first solution (or the best attempt)
  double angle_error = 0.0;                ///< rad
  int attempts = 0;
  int iterations = 0;
  double seconds = 0.0;
  bool ok() const { return status == Status::Solved; }
};
const char* toString(IkResult::Status status);

/// The palm at T_base_palm. `seed` is a full tree configuration (its hand part is kept). Throws
/// InvalidArgument for a wrong-sized or non-finite seed or target, or options out of range.
IkResult solveIk(const ArmModel& arm, const Transform& T_base_palm, const Eigen::VectorXd& seed, const IkOptions& options = {});

/// The pose error of the palm at q against a target: (position, angle), m and rad.
std::pair<double, double> palmError(const ArmModel& arm, const Eigen::VectorXd& q, const Transform& T_base_palm);

}  // namespace eigengrasp
