#pragma once
/// \file trajectory.hpp
/// Timing a reach's waypoints for a real controller: a cubic spline through every waypoint of each
/// segment (preshape, reach, approach, close, squeeze), at rest and with zero acceleration where segments meet and
/// at both ends (a free knot inside the first and the last interval of each segment makes the end
/// accelerations vanish), so the acceleration is continuous everywhere and the jerk bounded; its knot
/// times stretched until every joint keeps its velocity and acceleration limits. Between waypoints the
/// spline stays within `max_deviation` of the straight (collision-checked) segments: where it would not,
/// the segment gets extra knots on the straight line. The result is a JointTrajectory per group (arm and
/// hand, as ROS's trajectory_msgs/JointTrajectory): positions, velocities and accelerations at every knot.
/// A controller that interpolates quintically between knots (ros_control's) reproduces the spline exactly.
#include <string>
#include <vector>

#include "eigengrasp/reach/arm_model.hpp"

namespace eigengrasp {

struct Waypoint;

/// The parts of a reach: the hand opened to its pre-grasp at the start, the arm's planned path, the
/// straight approach, the fingers closing to the grasp, and the squeeze that presses the object.
enum class PathSegment { Preshape, Reach, Approach, Close, Squeeze };
/// "preshape", "reach", "approach", "close", "squeeze" (the trajectory files' names).
const char* toString(PathSegment segment);

struct TrajectoryPoint {
  Eigen::VectorXd positions, velocities, accelerations;  ///< rad (m), rad/s, rad/s²
  double time_from_start = 0.0;                          ///< s
};
struct JointTrajectory {
  std::vector<std::string> joint_names;
  std::vector<TrajectoryPoint> points;
};

struct TimingOptions {
  double velocity_scale = 0.5;      ///< of ArmModel::velocityLimits(), (0, 1]
  double acceleration_scale = 0.5;  ///< of ArmModel::accelerationLimits(), (0, 1]
  double max_deviation = 0.01;      ///< rad (m for a prismatic joint): from the straight segments between waypoints
  int max_iterations = 200;         ///< of the knot-time stretching (a final uniform stretch makes the limits hold)
};

/// A reach's trajectory in time, as two groups that share their knot times.
struct TimedTrajectory {
  JointTrajectory arm, hand;
  std::vector<PathSegment> segments;   ///< per knot: the segment it belongs to
  std::vector<double> waypoint_times;  ///< per waypoint given: its time, s
  double duration = 0.0;               ///< s
  double max_deviation = 0.0;          ///< the largest found, from the straight segments
};

/// Times `path` (full configurations of `arm`'s tree). Throws InvalidArgument for an empty path, a
/// waypoint of the wrong size or not finite, or options out of range.
TimedTrajectory timeParameterize(const ArmModel& arm, const std::vector<Waypoint>& path,
                                 const TimingOptions& options = {});

/// The trajectory's largest |velocity| / limit and |acceleration| / limit over both groups, sampled
/// `samples` times per knot interval of the cubic (what a checker of the limits does).
std::pair<double, double> limitRatios(const ArmModel& arm, const TimedTrajectory& t, const TimingOptions& options = {},
                                      int samples = 20);

}  // namespace eigengrasp
