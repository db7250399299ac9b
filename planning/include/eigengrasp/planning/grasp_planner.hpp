#pragma once
/// \file grasp_planner.hpp
/// The eigengrasp planner (paper section III): annealing chains over eigengrasp amplitudes and the
/// wrist's approach, biased towards operator targets; low-energy states are closed to contact
/// (auto-grasp), and those whose contacts reach force closure are kept.
#include <any>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/hand/auto_grasp.hpp"
#include "eigengrasp/planning/energy.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"
#include "eigengrasp/planning/search_space.hpp"
#include "eigengrasp/planning/squeeze.hpp"
#include "eigengrasp/planning/termination.hpp"

namespace eigengrasp {

/// A plane the hand must stay above, in the object frame: n·p ≥ offset for every point of every link
/// (the table top under the object). GraspIt! plans among the world's obstacles; this is the one that
/// rules out most grasps of an object on a table.
struct SupportPlane {
  Vec3 normal{Vec3::UnitZ()};  ///< unit, pointing to the free side
  double offset = 0.0;         ///< m
};

/// The directions the hand may come from, in the object frame: its approach axis (the direction it moves
/// in along, search_space.hpp) within `half_angle` of `axis`. An arm reaches an object from its own side:
/// `run` sets one from the arm's shoulder (approachConeFrom, reach_scene.hpp), so the search spends no
/// steps on grasps the arm could not take. half_angle = π admits every direction.
struct ApproachCone {
  Vec3 axis{Vec3::UnitZ()};  ///< unit (normalized by the planner)
  double half_angle = 0.0;   ///< rad, (0, π]
};

struct PlannedGrasp;

/// PlannerOptions::accept's answer about one grasp.
struct GraspVerdict {
  bool keep = true;
  std::string reason;  ///< why it was dropped
  std::any detail;     ///< what the filter found, for a kept grasp (PlannedGrasp::accepted)
  /// The physics the filter found the grasp holds with, when not its own (a physics-in-the-loop search):
  /// it replaces the kept grasp's PlannedGrasp::squeeze.
  std::optional<SqueezePlan> squeeze;
  static GraspVerdict kept(std::any detail = {}) { return {true, {}, std::move(detail), std::nullopt}; }
  static GraspVerdict dropped(std::string why) { return {false, std::move(why), {}, std::nullopt}; }
};

struct PlannerOptions {
  /// Annealing chains. The work is split into this many chains whatever the thread count, and they
  /// advance in rounds of `round_steps` steps whose finds are merged in a fixed order, so a seed gives
  /// the same grasps on any number of threads when the stop is a step or grasp count.
  int chains = 4;
  int threads = 2;        ///< threads that run the chains (at most `chains` are used)
  long round_steps = 32;  ///< steps each chain takes between merges
  EnergyType energy = EnergyType::GuidedPotentialQuality;
  AnnealingParams annealing = AnnealingParams::online();
  long restart_steps = 1500;           ///< a chain re-anneals (k back to K0) after this many steps
  double contact_candidate_mm = 12.0;  ///< with the contact energy: states below this go to auto-grasp
  /// Every this many steps the lowest-energy state the chain accepted in them goes to auto-grasp too, as
  /// GraspIt!'s on-line planner tests states that improve on its best, not only closed ones (0: only
  /// states whose potential quality closes, or below contact_candidate_mm).
  long best_candidate_steps = 50;
  int max_grasps = 20;    ///< distinct grasps kept
  double distinct = 0.2;  ///< GraspIt!'s state distance below which two grasps are the same
  double approach_distance =
      0.03;            ///< before closing, the hand moves in along its approach until it touches, up to this, m
  int cone_edges = 8;  ///< friction cone edges in the wrench space
  /// The friction the kept grasps must close with: when > 0, every contact's μ is this in the closure
  /// test and ε (and on the kept contacts), instead of the hand file's materials (GraspIt!'s rubber
  /// fingertips carry μ = 1). The simulation's protocol has 0.6: a grasp that closes only with more
  /// friction than the world has slips there (docs/SIMULATION.md).
  double closure_friction = 0.0;
  /// Grasps whose ε (with those frictions) is below this are not kept (PlanResult::candidates_weak):
  /// a grasp just inside closure resists a push only with a large squeeze.
  double min_epsilon = 0.0;
  /// Grasps whose squeeze resists a smaller push than this are not kept (PlanResult::candidates_weak):
  /// SqueezePlan::margin, the largest push along ±x, ±y, ±z its planned forces resist inside every cone
  /// at the test's μ, N. The protocol pushes with 1 N. Unlike ε it does not shrink with the object's
  /// size, so a parallel jaw's two pads on a long object pass it when they hold.
  double min_margin = 0.0;
  /// How far from their targets targeted variables are searched (GraspSearchSpace::setTrustRegion).
  TrustRegion trust_region;
  /// Reject closed grasps whose links interpenetrate (SelfCollision).
  bool self_collision = true;
  std::uint64_t seed = 1;
  AutoGraspOptions auto_grasp;
  /// The hand stays above these planes in the searched pre-grasps (a state below one is illegal) and in
  /// the closed grasps (exact: every vertex of every link's collision mesh).
  std::vector<SupportPlane> support_planes;
  /// The searched pre-grasps approach from within this cone (a state outside it is illegal; a chain's
  /// seeds are drawn inside it unless the operator targets the approach direction).
  std::optional<ApproachCone> approach_cone;
  /// How each kept grasp's squeeze is made (PlannedGrasp::squeeze): the force plan by default, with the
  /// simulation's servos and friction (docs/SIMULATION.md). Given is not a planner's recipe.
  SqueezeOptions squeeze;
  /// Asked about each new force-closure grasp, from the finding thread (so concurrently): keep it, with
  /// what the filter found (kept on the grasp as PlannedGrasp::accepted, so a caller never computes it
  /// again: the reach's approach, say), or drop it with the reason (the arm cannot reach it). The
  /// function must own what it uses (it is stored in the options). OnlinePlanner asks it too. Dropped
  /// grasps do not count towards max_grasps.
  std::function<GraspVerdict(const PlannedGrasp&)> accept;
};

/// A target for one search variable, by name (see GraspSearchSpace::index).
struct PlannerTarget {
  std::string variable;
  double value = 0.0;
  double confidence = 0.0;  ///< σ ∈ [0, 1]
};

/// A form-closure grasp. Frames: object (the world of the planner's scene).
struct PlannedGrasp {
  /// The closed grasp's palm pose: the searched one, backed off (≤ 5 cm) along the approach if it penetrated
  /// the object, then moved in along the approach until a link touched (the wrist does not move while closing).
  Transform T_object_palm{Transform::Identity()};
  Eigen::VectorXd amplitudes;  ///< the searched (pre-grasp) eigengrasp amplitudes
  Eigen::VectorXd pre_grasp;   ///< pre-grasp posture (posture joints, rad / m)
  Eigen::VectorXd posture;     ///< closed posture after auto-grasp
  std::vector<GraspContact> contacts;
  /// The physics of the grasp (PlannerOptions::squeeze): where the fingers start the closing
  /// (squeeze.pre_grasp, DexGraspBench's pre-grasp; `pre_grasp` above is where the search stood, the
  /// arm's approach posture), the servo targets that press the object, the contact forces they were
  /// planned from and the margin.
  SqueezePlan squeeze;
  GraspQuality quality;         ///< ε and volume of the contacts' wrench space
  double energy = 0.0;          ///< search energy of the pre-grasp
  double time_found = 0.0;      ///< s since plan() started, when form closure was established
  double time_evaluated = 0.0;  ///< s since plan() started, when ε and volume were known
  std::vector<double> values;   ///< the search variables
  IntentDistance intent;        ///< how far it is from the targets (answers = true without any)
  int chain = 0;
  /// The step of its chain (round × round_steps + step in the round) when it was found: with `chain`,
  /// the order of discovery, the same on any thread count (time_found is a clock's).
  long step = 0;
  /// What PlannerOptions::accept found when it kept the grasp (empty without a filter): for the
  /// pipelines' approach test, the reach's approach (a ReachResult), passed on to the reach.
  std::any accepted;
};

enum class PlanStatus {
  Found,          ///< at least one form-closure grasp that answers the targets (any, without targets)
  FarFromIntent,  ///< form-closure grasps were found, but none within the targets' trust regions
  Timeout,        ///< the termination condition fired before any grasp was found
  NoLegalStart,   ///< the search never reached a legal state (the hand always penetrated the object)
  AllRejected,    ///< form-closure grasps were found, but PlannerOptions::accept dropped every one
  Cancelled,      ///< a cancel (TerminationCondition::cancelled) stopped the search before any grasp
};
const char* toString(PlanStatus status);

struct PlanResult {
  PlanStatus status = PlanStatus::Timeout;
  std::string reason;
  /// Those that answer the targets first, best ε first; then (up to max_grasps) form-closure grasps
  /// outside the trust regions, nearest first (PlannedGrasp::intent).
  std::vector<PlannedGrasp> grasps;
  int answering = 0;  ///< how many of `grasps` answer the targets (all of them without targets)
  long steps = 0;
  long legal_steps = 0;                ///< steps that moved to a (legal) neighbour
  long candidates = 0;                 ///< pre-grasps sent to auto-grasp
  long candidates_colliding = 0;       ///< … of which started in collision (auto-grasp refused them)
  long candidates_open = 0;            ///< … of which closed but not into force closure
  long candidates_self_colliding = 0;  ///< … of which closed with links through each other
  long candidates_weak = 0;            ///< … of which closed, with ε below PlannerOptions::min_epsilon
  long duplicates = 0;  ///< force-closure grasps within `distinct` of one kept in an earlier round (never asked about)
  long rejected = 0;    ///< force-closure grasps PlannerOptions::accept dropped
  std::string last_rejection;  ///< the reason it gave for the last of them
  StopReason stopped =
      StopReason::None;  ///< why the termination condition fired (None: max_grasps reached, or a failure)
  double seconds = 0.0;
  /// When the first of `grasps` was found, s after the search began (none: no grasp).
  std::optional<double> first_found;
};

class GraspPlanner {
 public:
  /// Builds the scene once. Throws InvalidArgument for an empty or open object mesh (metres, object frame).
  GraspPlanner(const HandModel& hand, std::shared_ptr<const Mesh> object, PlannerOptions options = {});
  ~GraspPlanner();

  const GraspSearchSpace& searchSpace() const;
  const PlannerOptions& options() const { return options_; }
  const HandScene& scene() const;

  /// Runs the chains until `termination` holds or max_grasps answering grasps are kept. It is checked
  /// with the steps and answering grasps at every round's end (so step and grasp counts stop at the same
  /// place on any thread count), and with those counts frozen at every step in between (for clocks).
  /// `on_found` is called for each new distinct answering grasp, one call at a time, as rounds are
  /// merged. Throws on a bad target.
  PlanResult plan(const std::vector<PlannerTarget>& targets, const TerminationCondition& termination,
                  const std::function<void(const PlannedGrasp&)>& on_found = {}) const;

  /// GraspIt!'s state distance between two palm poses: max(|Δt| / max radius, 0.5·|Δangle| / π).
  double distance(const Transform& a, const Transform& b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PlannerOptions options_;
};

}  // namespace eigengrasp
