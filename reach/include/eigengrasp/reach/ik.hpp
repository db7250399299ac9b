#pragma once
/// \file ik.hpp
/// Inverse kinematics of the palm: damped least squares (Levenberg–Marquardt on the 6-D pose error,
/// with the damping adapted to progress), inside the joint limits, from a seed and then from random
/// restarts, bounded by its iterations and restarts and by a TerminationCondition (its steps are the
/// iterations). Only the arm's joints move; the hand keeps the seed's posture. Without a clock in the
/// condition, the same call gives the same answer on any machine.
#include <string>
#include <vector>

#include "eigengrasp/core/termination.hpp"
#include "eigengrasp/reach/arm_model.hpp"

namespace eigengrasp {

struct IkOptions {
  double position_tolerance = 2e-4;  ///< m
  double angle_tolerance = 1e-3;     ///< rad
  int max_iterations = 100;          ///< per attempt
  int max_restarts = 50;             ///< random starts after the seed
  int solutions = 1;                 ///< stop after this many distinct solutions
  double distinct = 0.1;             ///< rad: solutions closer than this (max over joints) are one
  unsigned seed = 1;                 ///< the restarts' random generator
};

struct IkResult {
  enum class Status { Solved, NotSolved, Stopped };  ///< Stopped: the termination condition fired first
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
IkResult solveIk(const ArmModel& arm, const Transform& T_base_palm, const Eigen::VectorXd& seed, const IkOptions& options = {},
                 const TerminationCondition& stop = TerminationCondition::never());

/// The pose error of the palm at q against a target: (position, angle), m and rad.
std::pair<double, double> palmError(const ArmModel& arm, const Eigen::VectorXd& q, const Transform& T_base_palm);

}  // namespace eigengrasp
