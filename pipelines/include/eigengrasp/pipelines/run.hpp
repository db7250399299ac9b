#pragma once
/// \file run.hpp
/// One scene from what the camera sees to an executable grasp, as a free algorithm over a value
/// (Pinocchio's style) with OMPL's habits (a termination condition, typed statuses):
///
///     RunResult r = runScene(loadRunScene("run.yaml"), {}, TerminationCondition::timeBudget(30));
///
/// Stages: load (camera and image, or cloud and models; the arm and hand), localize (tags, or the
/// cloud's clusters registered to the models), select (the target), plan (grasps biased by the intent,
/// each passing the reach's approach test while planning), reach (rank by reachability and plan the arm's
/// motion, timed). Each stage has a status, a reason and its time; the run has one outcome. The run scene
/// file (docs/FORMATS.md) is read and checked before anything runs.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/core/termination.hpp"
#include "eigengrasp/perception/apriltag.hpp"
#include "eigengrasp/pipelines/plan_for.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/reach/reach_planner.hpp"
#include "eigengrasp/simulation/grasp_simulation.hpp"

namespace eigengrasp {

struct RunScene {
  std::filesystem::path file;  ///< the scene file; relative paths are relative to its folder
  // Tags: camera, image and registry; or a point cloud and its models.
  std::filesystem::path camera, image, registry;
  std::filesystem::path cloud, models;  ///< empty when absent
  bool unknown_as_hull = true;
  Transform T_world_camera = Transform::Identity();
  TagDetectorOptions detector;
  std::string arm = "panda", hand;  ///< names or paths (relative to the scene); hand empty: the arm's
  std::optional<SceneObject> table;
  // The target: exactly one of these.
  std::string target_name;
  std::optional<int> target_tag;
  std::optional<Vec3> target_nearest;  ///< world
  std::vector<PlannerTarget> intent;
  // Planning, per round.
  double budget = 1.0;  ///< s
  long max_steps = 0;   ///< 0: none
  /// Once a grasp is kept (it passed the approach test), planning goes on at most this long for better
  /// ones, s (plan.settle; 0: until max_grasps or the budget). A clock: a run bounded by max_steps alone
  /// gives the same grasps on any machine only without it.
  double settle = 0.0;
  /// The planner's approach cone (PlannerOptions::approach_cone): directions within this angle of the
  /// line from the arm's shoulder to the target (approachConeFrom), rad (plan.approach_cone; π: every
  /// direction). 75° admits a top grasp of an object up to ~0.7 m out on a Panda's table. Not applied
  /// when the intent targets θ or φ: the operator aims the approach then.
  double approach_cone = 75.0 * 3.14159265358979323846 / 180.0;
  PlannerOptions planner;
  /// What the grasps are planned for (plan.plan_for: physics, the default, or geometry; plan_for.hpp),
  /// and the keys that override its settings (plan.closure_friction, min_epsilon, min_margin, plan_on).
  /// They set `planner`'s closure requirements for the run's hand.
  PlanFor plan_for = PlanFor::Physics;
  PlanProfileOverrides plan;
  /// Keep only grasps that hold in MuJoCo (plan.simulate: force | tabletop; docs/SIMULATION.md): each
  /// force-closure grasp is simulated while planning, before the approach test, so the reach goes to
  /// the first reachable grasp that holds.
  std::optional<SimProtocol> simulate;
  // Reach.
  ReachOptions reach;
  int count = 1, rounds = 3;
  bool prefilter = true;

  bool fromCloud() const { return !cloud.empty(); }
};

/// Reads and checks a run scene. Throws Error naming the file and the key: an unknown key (with the keys
/// allowed there), a value of the wrong type or out of its range, a missing part.
RunScene loadRunScene(const std::filesystem::path& path);

/// What a caller may set beyond the scene file (the stop condition is an argument).
struct RunOptions {
  /// The planner's seed of the first round, instead of the scene's plan.seed (a benchmark over seeds).
  std::optional<std::uint64_t> seed;
};

enum class RunStage { Load, Localize, Select, Plan, Reach };
const char* toString(RunStage stage);
enum class StageStatus { NotRun, Ok, Failed, BadInput, Stopped };
const char* toString(StageStatus status);

/// How a run ended (one of them; the CLI's exit code follows: 0 Reached, 2 BadInput, 1 the rest).
enum class RunOutcome {
  Reached,           ///< a grasp and the arm's trajectory to it
  BadInput,          ///< a file or value is wrong (the reason names it)
  NoTable,           ///< a cloud with no table plane
  NothingInView,     ///< no object of the registry (or no cluster) seen
  TargetNotInView,   ///< the named target is not among what was seen
  OutOfReach,        ///< the target is farther than the arm with its hand can reach
  NoGrasp,           ///< no form-closure grasp in the rounds
  NoneApproachable,  ///< grasps were found, but the arm could approach none of them
  NoneHeld,          ///< grasps were found, but none held in simulation (plan.simulate)
  NoneReachable,     ///< approachable grasps, but no path reached any
  Stopped,           ///< the termination condition fired first
};
const char* toString(RunOutcome outcome);

struct StageReport {
  RunStage stage;
  StageStatus status = StageStatus::NotRun;
  std::string reason;
  double seconds = 0.0;
};

/// A planning round of the run.
struct PlanRound {
  int round = 0;
  std::uint64_t seed = 0;
  PlanStatus status = PlanStatus::Timeout;
  std::string reason;
  std::size_t grasps = 0;
  long steps = 0, dropped_unreachable = 0;
  /// What became of the pre-grasps sent to auto-grasp (PlanResult's counters): tried, of which started in
  /// collision, closed without force closure, closed through the hand itself, closed with ε below min_epsilon.
  long candidates = 0, colliding = 0, open = 0, self_colliding = 0, weak = 0;
  std::optional<double>
      first_seconds;  ///< when the round's first kept grasp was found, s after its search began (none: no grasp)
};
/// A grasp the reach tried, by its index in RunResult::grasps.
struct TriedGrasp {
  int grasp = -1, round = 0;
  ReachResult::Status status = ReachResult::Status::NoPath;
  std::string reason;
  double seconds = 0.0;
};

struct RunResult {
  RunOutcome outcome = RunOutcome::BadInput;
  std::string reason;               ///< the failing stage's reason, or the reached grasp's
  std::vector<StageReport> stages;  ///< load, localize, select, plan, reach
  double seconds = 0.0;
  // What was found, as far as the run got.
  std::string arm, hand;
  Transform T_world_camera{Transform::Identity()};
  std::vector<LocalizedObject> objects;  ///< camera frame
  std::optional<SceneObject> table;      ///< the scene's, or the segmented plane's (table_from_plane)
  bool table_from_plane = false;
  std::string target;
  std::vector<PlanRound> rounds;
  long not_held = 0;                 ///< force-closure grasps dropped because they did not hold in simulation
  std::vector<PlannedGrasp> grasps;  ///< every round's, in the order tried (target frame)
  std::vector<TriedGrasp> tried;
  int chosen = -1;                        ///< index into grasps of the reached one
  ReachResult reach;                      ///< the chosen grasp's reach (timed trajectory)
  std::optional<ReachScene> scene;        ///< the reach scene (world = the arm's base)
  std::optional<GraspSearchSpace> space;  ///< the planner's search space (the grasps' variables)
  std::optional<PlanProfile> profile;     ///< what the grasps were planned with (RunScene::plan_for and its overrides)
  bool ok() const { return outcome == RunOutcome::Reached; }
  const StageReport& stage(RunStage s) const { return stages[static_cast<std::size_t>(s)]; }
  const PlannedGrasp* chosenGrasp() const { return chosen >= 0 ? &grasps[static_cast<std::size_t>(chosen)] : nullptr; }
};

/// Runs the scene. Never throws for bad input or an outcome: both are in the result (a bug may still
/// throw). `stop` bounds the whole run: it is passed to the planner's rounds and to the reach.
RunResult runScene(const RunScene& scene, const RunOptions& options = {},
                   const TerminationCondition& stop = TerminationCondition::never());
/// Reads the scene file (loadRunScene), then runs it; a bad file is the load stage's BadInput. `scene`
/// receives what was read (for saveRunOutputs).
RunResult runScene(const std::filesystem::path& scene_file, RunScene& scene, const RunOptions& options = {},
                   const TerminationCondition& stop = TerminationCondition::never());

/// What the CLI writes for a run (docs/FORMATS.md, eigengrasp.run/1): result.json, and for a reached
/// grasp trajectory.json (arm and hand groups), grasp.moveit.json and scene.gltf (Y-up, the arm nested as
/// its tree, the trajectory animated), and reach.png unless `picture_size` is 0. Returns the files written.
std::vector<std::filesystem::path> saveRunOutputs(const RunResult& result, const RunScene& scene,
                                                  const std::filesystem::path& dir, int picture_size = 480);
std::string runResultJson(const RunResult& result, const RunScene& scene);

}  // namespace eigengrasp
