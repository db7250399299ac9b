// OMPL's one translation unit.
#include "eigengrasp/reach/reach_planner.hpp"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {
namespace ob = ompl::base;
namespace og = ompl::geometric;

const char* toString(ReachResult::Status s) {
  switch (s) {
    case ReachResult::Status::Reached:
      return "reached";
    case ReachResult::Status::NoIk:
      return "no_ik";
    case ReachResult::Status::PreGraspInCollision:
      return "pre_grasp_in_collision";
    case ReachResult::Status::GraspInCollision:
      return "grasp_in_collision";
    case ReachResult::Status::ApproachBlocked:
      return "approach_blocked";
    case ReachResult::Status::NoPath:
      return "no_path";
    case ReachResult::Status::Timeout:
      return "timeout";
    case ReachResult::Status::StartInCollision:
      return "start_in_collision";
    case ReachResult::Status::Stopped:
      return "stopped";
  }
  return "?";
}

namespace {
// Generators seeded per call (OMPL seeds each RNG from a process-wide sequence, so a call's samples would
// depend on every OMPL object made before it): the state sampler, RRTConnect's own generator and the
// path simplifier's.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, unsigned seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};
class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, unsigned seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed + 1);
  }
};
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, unsigned seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed + 2);
  }
};

using Factory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&, unsigned)>;
const std::map<std::string, Factory>& planners() {
  static const std::map<std::string, Factory> m = {
      {"RRTConnect",
       [](const auto& si, unsigned seed) -> ob::PlannerPtr { return std::make_shared<SeededRRTConnect>(si, seed); }},
      {"RRT", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::RRT>(si); }},
      {"RRTstar", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::RRTstar>(si); }},
      {"LazyRRT", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::LazyRRT>(si); }},
      {"TRRT", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::TRRT>(si); }},
      {"BiTRRT", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::BiTRRT>(si); }},
      {"PRM", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::PRM>(si); }},
      {"PRMstar", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::PRMstar>(si); }},
      {"LazyPRM", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::LazyPRM>(si); }},
      {"KPIECE1", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::KPIECE1>(si); }},
      {"BKPIECE1", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::BKPIECE1>(si); }},
      {"LBKPIECE1", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::LBKPIECE1>(si); }},
      {"EST", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::EST>(si); }},
      {"BiEST", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::BiEST>(si); }},
      {"SBL", [](const auto& si, unsigned) -> ob::PlannerPtr { return std::make_shared<og::SBL>(si); }},
  };
  return m;
}

void initOmpl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });  // statuses carry the reasons
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

std::vector<std::string> plannerNames() {
  std::vector<std::string> names;
  for (const auto& [name, f] : planners()) names.push_back(name);
  return names;
}

ReachResult planApproach(const CollisionWorld& world, const Eigen::VectorXd& q_start, const ReachGoal& goal, int target,
                         const ReachOptions& o, const TerminationCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  const ArmModel& arm = world.arm();
  const KinematicTree& tree = arm.tree();
  const int n = arm.armDofs();
  const int hp = arm.hand().postureSize();
  if (q_start.size() != tree.numDofs() || !q_start.allFinite())
    throw Error(ErrorCode::InvalidArgument, "reach",
                "the start must have " + std::to_string(tree.numDofs()) + " finite values");
  if (goal.pre_grasp.size() != hp || goal.grasp.size() != hp || !goal.pre_grasp.allFinite() || !goal.grasp.allFinite())
    throw Error(ErrorCode::InvalidArgument, "reach",
                "the goal's postures must have " + std::to_string(hp) + " finite values");
  if (goal.squeeze.size() != 0 && (goal.squeeze.size() != hp || !goal.squeeze.allFinite()))
    throw Error(ErrorCode::InvalidArgument, "reach",
                "the goal's squeeze must be empty or have " + std::to_string(hp) + " finite values");
  if (!goal.T_base_palm.matrix().allFinite())
    throw Error(ErrorCode::InvalidArgument, "reach", "the goal pose is not finite");
  if (target < -1 || target >= world.numObjects())
    throw Error(ErrorCode::InvalidArgument, "reach", "no world object " + std::to_string(target));
  validateReachOptions(o, "reach");
  ReachResult r;
  KinematicData data = tree.makeData();
  auto finish = [&](ReachResult::Status s, std::string why) {
    r.status = s;
    r.reason = std::move(why);
    r.seconds = since(t0);
    return r;
  };
  if (const auto c = world.check(q_start, data); !c.valid)
    return finish(ReachResult::Status::StartInCollision, "the start is in collision: " + c.what);

  // The approach: the palm moves along its approach direction (base frame) into the grasp.
  const Vec3 dir = (goal.T_base_palm.linear() * arm.T_palm_approach().linear().col(2)).normalized();
  auto palmAt = [&](double back) {  // the grasp pose moved back by `back` metres
    Transform T = goal.T_base_palm;
    T.translation() -= back * dir;
    return T;
  };
  const Eigen::VectorXd seed = arm.configuration(arm.armPart(q_start), goal.pre_grasp);
  IkOptions ik = o.ik;
  ik.solutions = o.ik_solutions;
  ik.seed = o.seed;
  const auto ik0 = std::chrono::steady_clock::now();
  const IkResult pre = solveIk(arm, palmAt(o.standoff), seed, ik, stop);
  r.ik_seconds += since(ik0);
  if (pre.status == IkResult::Status::Stopped)
    return finish(ReachResult::Status::Stopped, "stopped during the pre-grasp's IK: " + pre.reason);
  if (!pre.ok()) return finish(ReachResult::Status::NoIk, "no IK for the pre-grasp: " + pre.reason);

  // For each pre-grasp solution: free of collision, then the straight approach and the closing.
  const int steps = std::max(1, static_cast<int>(std::ceil(o.standoff / o.approach_step)));
  std::vector<Waypoint> approach, closing;
  std::string last_failure;
  ReachResult::Status last_status = ReachResult::Status::PreGraspInCollision;
  bool found = false;
  for (const Eigen::VectorXd& q_pre : pre.solutions) {
    if (const auto c = world.check(q_pre, data); !c.valid) {
      last_failure = "the pre-grasp is in collision: " + c.what;
      continue;
    }
    approach.assign(1, {0.0, q_pre, PathSegment::Approach});
    bool blocked = false;
    IkOptions step_ik = o.ik;
    step_ik.max_restarts = 0;  // continue from the last step: the same IK branch
    for (int k = 1; k <= steps && !blocked; ++k) {
      const double back = o.standoff * (1.0 - static_cast<double>(k) / steps);
      const auto t_ik = std::chrono::steady_clock::now();
      const IkResult s = solveIk(arm, palmAt(back), approach.back().q, step_ik, stop);
      r.ik_seconds += since(t_ik);
      if (!s.ok()) {
        blocked = true, last_status = ReachResult::Status::ApproachBlocked;
        last_failure = "the approach leaves the arm's reach " + std::to_string(back) + " m before the grasp";
        break;
      }
      const Eigen::VectorXd& q = s.solutions.front();
      if ((q.head(n) - approach.back().q.head(n)).cwiseAbs().maxCoeff() > 0.25) {
        blocked = true, last_status = ReachResult::Status::ApproachBlocked;
        last_failure = "the approach needs a joint to jump (a singularity or a limit) " + std::to_string(back) +
                       " m before the grasp";
        break;
      }
      const auto c = world.check(q, data, back <= o.contact_allowance + 1e-9 ? target : -1);
      if (!c.valid) {
        blocked = true, last_status = ReachResult::Status::ApproachBlocked;
        last_failure = "the approach collides " + std::to_string(back) + " m before the grasp: " + c.what;
        break;
      }
      approach.push_back({0.0, q, PathSegment::Approach});
    }
    if (blocked) continue;
    // Closing: the hand from its pre-grasp posture to the grasp; it may touch the target now. Then the
    // squeeze: the fingers press on into the target, clear of the rest.
    closing.clear();
    auto moveHand = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to, int steps, PathSegment segment,
                        const char* doing) {
      for (int k = 1; k <= steps; ++k) {
        const Eigen::VectorXd posture = from + (to - from) * (static_cast<double>(k) / steps);
        const Eigen::VectorXd q = arm.configuration(arm.armPart(approach.back().q), posture);
        if (const auto c = world.check(q, data, target); !c.valid) {
          last_status = ReachResult::Status::GraspInCollision;
          last_failure = std::string(doing) + " the hand collides: " + c.what;
          return false;
        }
        closing.push_back({0.0, q, segment});
      }
      return true;
    };
    const int squeeze_steps = goal.squeeze.size() ? std::max(1, o.close_steps / 2) : 0;
    const bool closes = moveHand(goal.pre_grasp, goal.grasp, o.close_steps, PathSegment::Close, "closing") &&
                        moveHand(goal.grasp, goal.squeeze, squeeze_steps, PathSegment::Squeeze, "squeezing");
    if (!closes) continue;
    r.q_pre_grasp = q_pre;
    r.q_grasp = closing[static_cast<std::size_t>(o.close_steps - 1)].q;
    if (squeeze_steps > 0) r.q_squeeze = closing.back().q;
    found = true;
    break;
  }
  if (!found) return finish(last_status, last_failure);
  r.trajectory = std::move(approach);
  for (auto& w : closing) r.trajectory.push_back(std::move(w));
  return finish(ReachResult::Status::Reached,
                "the approach and the closing are free: " + std::to_string(r.trajectory.size() - closing.size() - 1) +
                    " approach steps over " + std::to_string(o.standoff) + " m");
}

ReachResult planReach(const CollisionWorld& world, const Eigen::VectorXd& q_start, const ReachGoal& goal, int target,
                      const ReachOptions& o, const TerminationCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  ReachResult r;
  if (goal.approach && goal.approach->ok()) {  // found before (the planner's accept filter): go on from it
    validateReachOptions(o, "reach");
    if (goal.approach->q_pre_grasp.size() != world.arm().tree().numDofs() || goal.approach->trajectory.empty())
      throw Error(ErrorCode::InvalidArgument, "reach", "the goal's approach does not belong to this arm");
    r = *goal.approach;
    r.seconds = 0.0;
  } else {
    r = planApproach(world, q_start, goal, target, o, stop);
  }
  if (!r.ok()) return r;
  initOmpl();
  const ArmModel& arm = world.arm();
  const KinematicTree& tree = arm.tree();
  const int n = arm.armDofs();
  KinematicData data = tree.makeData();
  auto finish = [&](ReachResult::Status s, std::string why) {
    r.status = s;
    r.reason = std::move(why);
    r.seconds = since(t0);
    if (s != ReachResult::Status::Reached) r.trajectory.clear();
    return r;
  };
  std::vector<Waypoint> approach, closing;  // planApproach's, from the pre-grasp on
  for (auto& w : r.trajectory)
    (w.segment == PathSegment::Close || w.segment == PathSegment::Squeeze ? closing : approach).push_back(std::move(w));
  r.trajectory.clear();

  // Preshape at the start (the hand to its pre-grasp posture), then OMPL from there to the pre-grasp.
  std::vector<Waypoint> traj{{0.0, q_start, PathSegment::Preshape}};
  const Eigen::VectorXd q_shaped = arm.configuration(arm.armPart(q_start), goal.pre_grasp);
  if ((q_shaped - q_start).cwiseAbs().maxCoeff() > 1e-12) {
    for (int k = 1; k <= o.close_steps; ++k) {
      const Eigen::VectorXd q = q_start + (q_shaped - q_start) * (static_cast<double>(k) / o.close_steps);
      if (const auto c = world.check(q, data); !c.valid)
        return finish(ReachResult::Status::StartInCollision, "opening the hand at the start collides: " + c.what);
    }
    traj.push_back({0.0, q_shaped, PathSegment::Preshape});
  }
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
  ob::RealVectorBounds bounds(static_cast<unsigned>(n));
  for (int i = 0; i < n; ++i)
    bounds.setLow(static_cast<unsigned>(i), tree.lowerLimits()[i]),
        bounds.setHigh(static_cast<unsigned>(i), tree.upperLimits()[i]);
  space->setBounds(bounds);
  const unsigned seed = o.seed;
  space->setStateSamplerAllocator(
      [seed](const ob::StateSpace* sp) -> ob::StateSamplerPtr { return std::make_shared<SeededSampler>(sp, seed); });
  og::SimpleSetup ss(space);
  Eigen::VectorXd q_check = q_shaped;
  KinematicData check_data = tree.makeData();
  ss.setStateValidityChecker([&](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    for (int i = 0; i < n; ++i) q_check[i] = v->values[i];
    return world.isValid(q_check, check_data);
  });
  ss.getSpaceInformation()->setStateValidityCheckingResolution(o.resolution / space->getMaximumExtent());
  ob::ScopedState<> start(space), goal_state(space);
  for (int i = 0; i < n; ++i)
    start[static_cast<unsigned>(i)] = q_shaped[i], goal_state[static_cast<unsigned>(i)] = r.q_pre_grasp[i];
  ss.setStartAndGoalStates(start, goal_state);
  ss.setPlanner(planners().at(o.planner)(ss.getSpaceInformation(), seed));
  const auto tp = std::chrono::steady_clock::now();
  // OMPL asks its condition once per iteration: those are the steps the caller's condition sees.
  long checks = 0;
  StopReason stopped = StopReason::None;
  const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      ob::timedPlannerTerminationCondition(o.plan_time), ob::PlannerTerminationCondition([&] {
        if (stopped == StopReason::None) stopped = stop.why({checks++, 0});
        return stopped != StopReason::None;
      }));
  const ob::PlannerStatus status = ss.solve(ptc);
  if (status == ob::PlannerStatus::EXACT_SOLUTION && o.shortcut_steps > 0) {
    // Bounded simplification: drop needless vertices, then a fixed number of shortcut attempts. (OMPL's
    // simplify(path, time) makes at least one full pass, 20–30 ms here, whatever the time given.)
    SeededSimplifier simplifier(ss.getSpaceInformation(), seed);
    og::PathGeometric& p = ss.getSolutionPath();
    simplifier.reduceVertices(p, static_cast<unsigned>(o.shortcut_steps));
    simplifier.shortcutPath(p, static_cast<unsigned>(o.shortcut_steps));
  }
  r.plan_seconds = since(tp);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    if (stopped != StopReason::None)
      return finish(ReachResult::Status::Stopped,
                    o.planner + " stopped (" + std::string(toString(stopped)) + ") before a path");
    if (status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
      return finish(ReachResult::Status::Timeout,
                    o.planner + " found no path to the pre-grasp within " + std::to_string(o.plan_time) + " s");
    return finish(ReachResult::Status::NoPath, o.planner + ": " + status.asString());
  }
  const og::PathGeometric& path = ss.getSolutionPath();
  for (std::size_t k = 1; k < path.getStateCount(); ++k) {
    const auto* v = path.getState(k)->as<ob::RealVectorStateSpace::StateType>();
    Eigen::VectorXd q = q_shaped;
    for (int i = 0; i < n; ++i) q[i] = v->values[i];
    traj.push_back({0.0, q, PathSegment::Reach});
  }
  traj.back().q = r.q_pre_grasp;  // exactly the IK solution
  for (std::size_t k = 1; k < approach.size(); ++k) traj.push_back(approach[k]);
  for (const auto& w : closing) traj.push_back(w);
  r.trajectory = std::move(traj);
  if (o.time_parameterize) {
    r.timed = timeParameterize(arm, r.trajectory, o.timing);
    for (std::size_t k = 0; k < r.trajectory.size(); ++k) r.trajectory[k].t = r.timed.waypoint_times[k];
  }
  return finish(ReachResult::Status::Reached, "reached: " + std::to_string(r.trajectory.size()) + " waypoints, " +
                                                  std::to_string(approach.size() - 1) + " approach steps over " +
                                                  std::to_string(o.standoff) + " m");
}

void validateReachOptions(const ReachOptions& o, const std::string& where) {
  if (!planners().count(o.planner)) {
    std::string all;
    for (const auto& name : plannerNames()) all += (all.empty() ? "" : ", ") + name;
    throw Error(ErrorCode::InvalidArgument, where, "unknown planner '" + o.planner + "' (one of " + all + ")");
  }
  auto in = [&](double v, double lo, double hi, bool open_low, const char* what, const char* unit) {
    if (!(open_low ? v > lo : v >= lo) || !(v <= hi))
      throw Error(ErrorCode::InvalidArgument, where,
                  std::string(what) + " " + std::to_string(v) + " is outside " + (open_low ? "(" : "[") +
                      std::to_string(lo) + ", " + std::to_string(hi) + "] " + unit);
  };
  in(o.plan_time, 0.0, 3600.0, true, "plan time", "s");
  in(o.resolution, 0.005, 0.5, false, "resolution", "rad");
  in(o.standoff, 0.0, 1.0, false, "standoff", "m");
  in(o.approach_step, 0.0005, 0.1, false, "approach step", "m");
  if (o.standoff / o.approach_step > 2000)
    throw Error(ErrorCode::InvalidArgument, where,
                "the standoff over the approach step makes more than 2000 approach steps");
  in(o.contact_allowance, 0.0, 0.1, false, "contact allowance", "m");
  in(o.close_steps, 1, 1000, false, "close steps", "");
  in(o.timing.velocity_scale, 0.0, 1.0, true, "velocity scale", "");
  in(o.timing.acceleration_scale, 0.0, 1.0, true, "acceleration scale", "");
  in(o.timing.max_deviation, 0.0, 0.5, true, "trajectory deviation", "rad");
  in(o.ik_solutions, 1, 100, false, "IK solutions", "");
  in(o.shortcut_steps, 0, 10000, false, "shortcut steps", "");
  in(o.ik.position_tolerance, 0.0, 0.1, true, "IK position tolerance", "m");
  in(o.ik.angle_tolerance, 0.0, 0.5, true, "IK angle tolerance", "rad");
  in(o.ik.max_iterations, 1, 10000, false, "IK iterations", "");
  in(o.ik.max_restarts, 0, 10000, false, "IK restarts", "");
}

Ranking rankByReachability(const CollisionWorld& world, const Eigen::VectorXd& q_start,
                           const std::vector<ReachGoal>& goals, int target, int n, const ReachOptions& options,
                           const TerminationCondition& stop) {
  if (n < 1) throw Error(ErrorCode::InvalidArgument, "reach", "ask for at least one reachable grasp");
  validateReachOptions(options, "reach");
  Ranking out;
  for (std::size_t i = 0; i < goals.size() && static_cast<int>(out.reachable.size()) < n; ++i) {
    if (const StopReason why = stop.why({static_cast<long>(i), static_cast<int>(out.reachable.size())});
        why != StopReason::None) {
      out.untried = static_cast<int>(goals.size() - i);
      out.stopped = why;
      break;
    }
    RankedGrasp g{static_cast<int>(i), planReach(world, q_start, goals[i], target, options, stop)};
    (g.result.ok() ? out.reachable : out.failed).push_back(std::move(g));
    if (!out.failed.empty() && out.failed.back().result.status == ReachResult::Status::StartInCollision)
      break;  // no grasp can do better
  }
  return out;
}

}  // namespace eigengrasp
