#pragma once
/// \file reach_planner.hpp
/// Planning the arm's reach to a planned grasp: home → pre-grasp (a stand-off back along the hand's
/// approach direction) by OMPL in joint space, then a straight approach to the grasp pose (IK at every
/// step, checked for collision), then closing the hand. The output is the checked waypoints and their
/// timing under the arm's velocity and acceleration limits (trajectory.hpp). `rankByReachability` walks
/// the planner's grasps in quality order and keeps the first N that can be reached, with the reason for
/// each that cannot. Every call takes a TerminationCondition and seeds its own random generators
/// (ReachOptions::seed), so a call gives the same answer whatever ran before it in the process.
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/reach/collision_world.hpp"
#include "eigengrasp/reach/ik.hpp"
#include "eigengrasp/reach/trajectory.hpp"

namespace eigengrasp {

struct ReachOptions {
  std::string planner = "RRTConnect";  ///< any of plannerNames()
  double plan_time = 1.0;              ///< s, the OMPL solve's budget
  int shortcut_steps = 40;             ///< path simplification: vertex-removal and shortcut attempts (0: none)
  double resolution = 0.02;            ///< rad: the longest joint-space step between checked states
  double standoff = 0.10;              ///< m: the pre-grasp, back along the approach direction
  double approach_step = 0.005;        ///< m between the approach's checked poses
  double contact_allowance = 0.01;     ///< m: over the approach's last part the hand may touch the target
  int close_steps = 10;                ///< checked postures while closing
  bool time_parameterize = true;       ///< time the waypoints (ReachResult::timed)
  TimingOptions timing;                ///< the limits' scales and the spline's deviation
  int ik_solutions = 4;                ///< distinct pre-grasp IK solutions tried
  IkOptions ik;
  /// This call's random seed: OMPL's state sampler, RRTConnect's and the path simplifier's generators
  /// and the IK restarts are seeded from it on every call (other OMPL planners' own generators are
  /// seeded from the process's).
  unsigned seed = 1;
};

/// The bounds every option must keep (docs/RELIABILITY.md), so that no search runs unbounded:
/// plan_time (0, 3600] s; resolution [0.005, 0.5] rad; standoff [0, 1] m; approach_step [0.0005, 0.1] m and at
/// most 2000 approach steps; contact_allowance [0, 0.1] m; close_steps [1, 1000]; timing's scales (0, 1];
/// ik_solutions [1, 100]; shortcut_steps [0, 10000]; IK tolerances > 0, max_iterations [1, 10000],
/// max_restarts [0, 10000]; an existing planner name.
/// Throws InvalidArgument naming `where` and the option.
void validateReachOptions(const ReachOptions& options, const std::string& where);

struct Waypoint {
  double t = 0.0;     ///< s from the start (0 everywhere if not timed)
  Eigen::VectorXd q;  ///< full tree configuration (arm, then hand), rad / m
  PathSegment segment = PathSegment::Reach;
};

struct ReachResult {
  /// Timeout: OMPL's plan_time ran out; Stopped: the caller's termination condition fired.
  enum class Status {
    Reached,
    NoIk,
    PreGraspInCollision,
    GraspInCollision,
    ApproachBlocked,
    NoPath,
    Timeout,
    StartInCollision,
    Stopped
  };
  Status status = Status::NoPath;
  std::string reason;
  std::vector<Waypoint> trajectory;      ///< the checked waypoints (t: the knot times when timed)
  TimedTrajectory timed;                 ///< arm and hand in time, when ReachOptions::time_parameterize
  Eigen::VectorXd q_pre_grasp, q_grasp;  ///< full configurations, when found
  Eigen::VectorXd q_squeeze;             ///< the squeeze's, when the goal has one (else empty)
  double ik_seconds = 0.0, plan_seconds = 0.0, seconds = 0.0;
  bool ok() const { return status == Status::Reached; }
};
const char* toString(ReachResult::Status status);

/// One grasp to reach, in the arm's base frame.
struct ReachGoal {
  Transform T_base_palm{Transform::Identity()};  ///< the palm of the closed grasp
  Eigen::VectorXd pre_grasp;                     ///< hand posture while reaching and approaching
  Eigen::VectorXd grasp;                         ///< the closed posture
  /// The squeeze's servo targets (PlannedGrasp::squeeze.posture): after the closing, the hand presses
  /// on to them (segment Squeeze, which may touch the target). Empty: no squeeze segment.
  Eigen::VectorXd squeeze;
  /// planApproach's result for this goal from the same start, when it is known (the planner's accept
  /// filter found it): planReach goes on from it instead of computing it again.
  std::shared_ptr<const ReachResult> approach;
};

/// The planners planReach can use by name.
std::vector<std::string> plannerNames();

/// The part of planReach that needs no motion planning: the start checked, IK of the pre-grasp, the
/// straight approach, the closing and the goal's squeeze, each checked. On success (status Reached, reason "the
/// approach and the closing are free…") q_pre_grasp and q_grasp are set and `trajectory` holds the untimed approach
/// (Approach, from the pre-grasp), closing (Close) and squeeze (Squeeze) waypoints; there is no path from the start
/// yet. A filter for planned grasps at a few milliseconds each (OMPL is the costly part). Throws as planReach.
ReachResult planApproach(const CollisionWorld& world, const Eigen::VectorXd& q_start, const ReachGoal& goal, int target,
                         const ReachOptions& options = {},
                         const TerminationCondition& stop = TerminationCondition::never());

/// Plans the reach from q_start (a full configuration) to the goal; `target` is the world object being
/// grasped (it may touch the hand only at the end of the approach and while closing), −1 for none.
/// OMPL stops at options.plan_time or when `stop` fires (its steps: OMPL's termination checks), IK on
/// its restarts or `stop`. A goal with its approach known goes on from it.
/// Throws InvalidArgument for wrong sizes, non-finite values, an unknown planner or options out of range.
ReachResult planReach(const CollisionWorld& world, const Eigen::VectorXd& q_start, const ReachGoal& goal, int target,
                      const ReachOptions& options = {},
                      const TerminationCondition& stop = TerminationCondition::never());

struct RankedGrasp {
  int index = -1;  ///< into the goals given
  ReachResult result;
};
struct Ranking {
  std::vector<RankedGrasp> reachable;  ///< the first N reached, in the order given
  std::vector<RankedGrasp> failed;     ///< each one tried and not reached, with its status and reason
  int untried = 0;                     ///< goals left when `stop` fired
  StopReason stopped = StopReason::None;
};
/// Goals in quality order (best first); stops after n reachable ones, or when `stop` fires (asked before
/// each goal with {goals tried, reachable found}, and inside each reach; `untried` counts the rest).
Ranking rankByReachability(const CollisionWorld& world, const Eigen::VectorXd& q_start,
                           const std::vector<ReachGoal>& goals, int target, int n, const ReachOptions& options = {},
                           const TerminationCondition& stop = TerminationCondition::never());

}  // namespace eigengrasp
