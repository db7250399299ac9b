#pragma once
/// \file eval.hpp
/// Evaluating the planner on a dataset: the dataset (docs/FORMATS.md, read and checked before a trial
/// runs), its trials (the full cross product objects × hands × σ × seeds, in a fixed order, shardable),
/// one trial as a free function over an `Evaluator` (the loaded models, shared by threads and by a
/// distributed run's workers), the trial's row that writes and reads its own CSV by column name, and the
/// report (HTML, plots, the best grasp per object):
///
///     const EvalDataset d = loadEvalDataset("ycb.yaml");
///     Evaluator ev(d);
///     for (const EvalTrial& t : evalTrials(d)) rows.push_back(runTrial(ev, t, TerminationCondition::never()));
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eigengrasp/core/termination.hpp"
#include "eigengrasp/pipelines/plan_for.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/reach/reach_planner.hpp"
#include "eigengrasp/simulation/validate.hpp"

namespace eigengrasp {

struct EvalDataset {
  std::vector<std::pair<std::string, std::filesystem::path>> objects;  // name, mesh file
  std::vector<std::string> hands;
  std::vector<double> sigmas;  // < 0: no target
  double budget = 1.0;
  long max_steps = 0;  // per trial (0: none): with one chain a trial, the same result on any machine
  int seeds = 10;
  std::vector<double> report_budgets{0.01, 0.03, 0.1, 0.3, 1.0};
  // Optional reach: each object stands on a table in front of the arm; a trial's grasp must pass the
  // approach test while planning (PlannerOptions::accept) and is then reached (planReach).
  bool reach = false;
  std::string arm = "panda";
  Vec3 place{0.5, 0.0, 0.0};   // where the object's lowest point stands, on the table top (z = place.z), arm base frame
  double yaw = 0.0;            // its turn about the vertical, rad
  Vec3 table{1.6, 1.2, 0.04};  // the table box's extents, m; its top centred 0.2 m behind the place (towards the arm)
  ReachOptions reach_options;
  // The planner's approach cone about the shoulder's line to the object (reach.approach_cone, rad; as
  // run's plan.approach_cone); π, the default here: every direction, as before the cone.
  double approach_cone = 3.14159265358979323846;
  // Optional physics (eigengrasp/simulation): each trial's grasp tested in MuJoCo (`simulate: force`),
  // or only grasps that hold kept while planning (`validate_in_simulation: true`, implies simulate).
  std::optional<SimProtocol> simulate;
  bool validate_in_simulation = false;
  // What the grasps are planned for (`plan_for`: physics, the default, or geometry; plan_for.hpp), and
  // the keys that override its settings: closure_friction, min_epsilon, min_margin, plan_on.
  PlanFor plan_for = PlanFor::Physics;
  PlanProfileOverrides plan;
};

/// Reads and checks a dataset. Throws Error naming the file and the key: an unknown key (with the keys
/// allowed there), a scalar where a list belongs, an empty list, a value outside its range, an object or
/// hand that does not resolve.
EvalDataset loadEvalDataset(const std::filesystem::path& path);

/// One trial of the cross product.
struct EvalTrial {
  std::string hand, object;
  std::filesystem::path mesh;
  double sigma = -1.0;  ///< < 0: no target
  int seed = 1;
  std::string id() const;  ///< hand/object/σ/seed, the row's key
};
/// The dataset's trials in their fixed order (hands, objects, σ, seeds); shard i of n takes every n-th
/// from the i-th. Throws InvalidArgument unless 0 ≤ shard < shards.
std::vector<EvalTrial> evalTrials(const EvalDataset& dataset, int shard = 0, int shards = 1);

/// One trial's outcome: a row of trials.csv. Written and read by column name (columns()), so a file with
/// its columns in another order, or with more of them, reads the same.
struct TrialRow {
  std::string trial, hand, object;
  double sigma = -1.0;  ///< < 0: none
  int seed = 0;
  bool found = false;           ///< a form-closure grasp that answers the targets (all grasps answer without targets)
  double time_found = 0.0;      ///< s; the budget when none
  double time_evaluated = 0.0;  ///< s
  double epsilon = 0.0, volume = 0.0;
  long steps = 0, candidates = 0;
  Transform T_object_palm{Transform::Identity()};
  Eigen::VectorXd posture;  ///< the closed posture (empty when not found)
  /// The grasp's physics (PlannedGrasp::squeeze; empty when not found): where the closing starts, the
  /// squeeze's servo targets, how they were made, and the planned contact forces (object frame, N).
  Eigen::VectorXd closing_start, squeeze;
  std::string squeeze_recipe, force_plan;
  double grip = 0.0, margin = 0.0;  ///< N
  std::vector<Vec3> forces;
  std::optional<bool> reached;  ///< the arm reached it (none: reach not run)
  double reach_seconds = 0.0;
  std::string reach_status;      ///< ReachResult's status, or no_grasp / no_approach
  std::optional<bool> sim_held;  ///< the grasp held in simulation (none: not simulated, or no grasp)
  std::string sim_outcome;       ///< SimOutcome's name
  std::string sim_failed;        ///< the push that failed (+x, …), or empty
  double sim_seconds = 0.0;      ///< the simulation's time (0 when validated while planning: counted in time_found)

  static const std::vector<std::string>& columns();
  static std::string csvHeader();
  std::string csvLine() const;
  /// A line under `header` (its columns by name). Throws ParseError naming `where` for a missing column
  /// or a malformed value.
  static TrialRow fromCsv(const std::vector<std::string>& header, const std::string& line, const std::string& where);
};
/// Every row of a trials.csv; throws for a malformed file, naming it and the line.
std::vector<TrialRow> readTrials(const std::filesystem::path& csv);
/// Writes rows as a trials.csv (header first).
void writeTrials(const std::filesystem::path& csv, const std::vector<TrialRow>& rows);

/// What the trials share, loaded once and kept: hands, meshes, each (hand, object)'s reference grasp
/// (the σ targets) and reach scene. Thread-safe: each item is made once, outside any lock held by
/// another item's maker.
class Evaluator {
 public:
  explicit Evaluator(EvalDataset dataset);
  ~Evaluator();
  const EvalDataset& dataset() const { return dataset_; }
  std::shared_ptr<const HandModel> hand(const std::string& name) const;
  std::shared_ptr<const Mesh> mesh(const EvalTrial& trial) const;
  /// What the trial plans on: the mesh, or (plan_on: hulls) its convex decomposition as one mesh.
  std::shared_ptr<const Mesh> plannedShape(const EvalTrial& trial) const;
  /// The planner's settings for the trial's hand (the dataset's plan_for and its overrides).
  PlanProfile profile(const EvalTrial& trial) const;
  /// The object's convex decomposition (through the cache on disk), made once per object.
  std::shared_ptr<const ConvexDecomposition> decomposition(const EvalTrial& trial) const;
  /// The reference grasp's variables as targets (confidence 0; a fixed seed, at most 200 000 steps).
  std::vector<PlannerTarget> referenceTargets(const EvalTrial& trial) const;
  /// The object on the table before the arm (dataset.reach only).
  std::shared_ptr<const ReachScene> reachScene(const EvalTrial& trial) const;
  /// That scene's collision world, built once per hand and object (dataset.reach only; null otherwise).
  std::shared_ptr<const CollisionWorld> collisionWorld(const EvalTrial& trial) const;
  /// The MuJoCo model of the trial's hand and object (dataset.simulate only), and workspaces for it.
  std::shared_ptr<SimulationDataPool> simulation(const EvalTrial& trial) const;

 private:
  struct Cache;
  EvalDataset dataset_;
  std::unique_ptr<Cache> cache_;
};

/// Runs one trial: plans (one chain, the trial's seed, max_grasps 1) under the dataset's budget and step
/// limit and `stop`; with reach, the grasp must pass the approach test while planning and is then reached;
/// with simulate, the grasp is tested in MuJoCo (or, validating, only grasps that hold are kept).
TrialRow runTrial(const Evaluator& evaluator, const EvalTrial& trial,
                  const TerminationCondition& stop = TerminationCondition::never());

struct EvalOptions {
  std::filesystem::path out = "eval";  ///< trials.csv (appended to: a rerun resumes), the report
  int shard = 0, shards = 1;
  int workers = 2;  ///< trials in parallel, one planner chain each
  bool report = true;
  /// Called after each trial (from the finishing worker, one at a time): done, total, the trial's id.
  std::function<void(int, int, const std::string&)> progress;
};
struct EvalSummary {
  int trials = 0, already_done = 0, ran = 0;
  double seconds = 0.0;
  StopReason stopped = StopReason::None;  ///< the condition fired before every trial ran
};
/// The dataset's trials of this shard not yet in out/trials.csv, in parallel, each appended as it
/// finishes; then the report. `stop` is asked before each trial and passed to it. Throws InvalidArgument
/// for an output folder that cannot be made or written; an exception in a worker stops the others and
/// is rethrown here.
EvalSummary runEval(const EvalDataset& dataset, const EvalOptions& options,
                    const TerminationCondition& stop = TerminationCondition::never());
/// Joins shards' trials.csv (a trial twice: the first kept) into out/trials.csv; returns the rows kept.
std::size_t mergeTrials(const std::vector<std::filesystem::path>& shard_dirs, const std::filesystem::path& out);
/// The report in `out`: index.html, success/time/ε plots (gnuplot), the best grasp of each object drawn
/// (with `dataset`, which knows the meshes). The working directory is left alone.
void writeEvalReport(const std::filesystem::path& out, const std::vector<TrialRow>& rows, const EvalDataset* dataset);

}  // namespace eigengrasp
