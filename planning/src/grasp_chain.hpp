#pragma once
#include <cmath>
#include <limits>
/// \file grasp_chain.hpp (private to the planning module)
/// One annealing chain of the eigengrasp planner and what it does with a low-energy state: back off,
/// approach to contact, close (auto-grasp), open fingers that closed into each other, and test form
/// closure. GraspPlanner runs `chains` of them in rounds for one set of targets; OnlinePlanner keeps one
/// per thread running and retargets them as intents arrive.
#include <atomic>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "eigengrasp/hand/self_collision.hpp"
#include "eigengrasp/planning/energy.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"
#include "eigengrasp/planning/search_space.hpp"
#include "eigengrasp/planning/simulated_annealing.hpp"

namespace eigengrasp::detail {

/// Points on the object's surface drawn uniformly by area (the antipodal jaw seed's contacts).
class SurfaceSampler {
public:
  SurfaceSampler() = default;
  /// Keeps a reference to `mesh`, which must outlive the sampler.
  explicit SurfaceSampler(const Mesh& mesh);
  bool empty() const { return cumulative_.empty(); }
  /// A uniform point of the surface and its face.
  std::pair<Vec3, int> sample(std::mt19937_64& rng) const;

private:
  const Mesh* mesh_ = nullptr;
  std::vector<double> cumulative_;  ///< running sum of the face areas
};

/// What a parallel jaw's seeds need, made once per planner (empty for other hands): points on the object
/// drawn by area, the open posture's amplitudes, how far the first pad reaches behind its contact
/// towards the palm (m, open), and the jaw's pre-shapes from open to closed (amplitudes, the contacts'
/// distance and midpoint in the approach frame; the openings decreasing, the first one open).
struct JawSeeding {
  JawSeeding() = default;
  /// Keeps a reference to `object`, which must outlive it. The hand must have parallel jaws.
  JawSeeding(const HandModel& hand, const Mesh& object);
  bool empty() const { return openings.empty(); }
  struct Opening {
    Eigen::VectorXd amplitudes;
    double opening = 0.0;
    Vec3 mid{Vec3::Zero()};
  };
  SurfaceSampler surface;
  Eigen::VectorXd open_amplitudes;
  double pad_behind = 0.0;
  std::vector<Opening> openings;
};

/// What the chains share, read-only.
struct ChainContext {
  const HandModel& hand;
  const HandScene& scene;
  const GraspEnergy& energy;
  Vec3 center;        ///< the object's centre of mass (object frame)
  double max_radius;  ///< the object's max radius: torque scale and state distance
  const PlannerOptions& options;
  const SelfCollision& self_collision;
  const Mesh& object;  ///< object frame (the jaw seed measures its width)
  const JawSeeding& jaw;  ///< empty unless the hand has parallel jaws
};

/// Counters all chains of one run add to.
struct ChainCounters {
  std::atomic<long> steps{0}, legal_steps{0}, candidates{0}, colliding{0}, self_colliding{0}, open{0}, rejected{0}, weak{0}, duplicates{0};
};

/// A pre-grasp closed into form closure (the LP test passed); ε is not computed yet.
struct ClosedGrasp {
  PlannedGrasp grasp;  ///< everything but quality, times and target distances
  std::vector<Wrench> wrenches;
};

/// GraspIt!'s state distance between two palm poses: max(|Δt| / max radius, 0.5·|Δangle| / π).
double stateDistance(const Transform& a, const Transform& b, double max_radius);

/// Makes each support plane's normal unit (scaling its offset) and the approach cone's axis unit; throws
/// InvalidArgument, from `who`, for a zero or non-finite one, or a cone's half angle outside (0, π].
void normalizeWorkspace(PlannerOptions& options, const char* who);
/// Throws InvalidArgument unless the object is a closed mesh enclosing a positive volume (an inside-out
/// mesh has its normals, and so every contact's friction cone, pointing into the object).
void requirePlannableObject(const Mesh* object, const char* who);

/// True if every link of the hand lies above every plane (exact: a link's bounding sphere first, then
/// its collision mesh's vertices, since a plane's free side is convex).
bool aboveSupports(const HandState& state, const std::vector<SupportPlane>& planes);
/// The approach direction (object frame) of the wrist variables θ, φ.
inline Vec3 approachDirection(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

class GraspChain {
public:
  /// The chain starts from a random state: targeted variables drawn within their trust regions (onto the
  /// target at σ = 1), the rest over their ranges.
  GraspChain(const ChainContext& context, const GraspSearchSpace& space, std::uint64_t seed, int id);
  GraspChain(const GraspChain&) = delete;  // its energy callbacks point at it
  GraspChain& operator=(const GraspChain&) = delete;

  /// New targets refine the search: every variable keeps its value, held into its new trust region
  /// (onto the target at σ = 1), and the schedule goes on where it was (no re-annealing).
  void retarget(const GraspSearchSpace& space);

  /// One annealing step; when it lands on a candidate that closes into form closure, that grasp.
  std::optional<ClosedGrasp> step(ChainCounters& counters);

  const std::vector<SearchVariable>& variables() const { return vars_; }
  int id() const { return id_; }

private:
  void seed();
  /// Whether the values' approach direction is inside the options' approach cone (true without one).
  bool inCone(const std::vector<double>& values) const;
  Vec3 seedJaws(const Vec3& surface, const Vec3& approach, const Vec3& seeded);
  /// A parallel jaw's antipodal seed (Dex-Net's sampler): two surface points facing each other within
  /// the friction cone, no farther apart than the open jaws, the pads' midpoint on theirs and the
  /// approach across the line between them, from the shallowest side where the hand is clear, inside
  /// every targeted variable's trust region. False, the values unchanged, when no pair was found in a
  /// few draws. Either way state_ is left at the last side tried (the caller re-evaluates).
  bool seedAntipodal();
  void evaluateCurrent();
  /// Closes the pre-grasp at `values` (state_ must be at them) and tests it for form closure.
  std::optional<ClosedGrasp> tryCandidate(ChainCounters& counters, const std::vector<double>& values, double energy);

  const ChainContext& ctx_;
  GraspSearchSpace space_;
  HandState state_;
  GraspEnergyData energy_data_;
  std::vector<SearchVariable> vars_;
  SimulatedAnnealing sa_;
  std::vector<double> values_;
  double energy_ = 0.0;
  /// GraspIt!'s on-line planner also tests states that improve on the best energy: the lowest-energy
  /// accepted state of each window of steps goes to auto-grasp at the window's end.
  double window_best_ = std::numeric_limits<double>::infinity();
  std::vector<double> window_values_;
  /// A parallel jaw's proposals: the chain's values kept while a proposal is seeded, the proposal, and
  /// the object's vertices in seedJaws' slab (reused).
  std::vector<double> kept_values_, proposal_;
  std::vector<Vec3> slab_;
  int id_ = 0;
  /// Pre-grasps this chain already closed (GraspIt!'s avoid list): a wrist pose and the amplitudes.
  std::vector<std::pair<Transform, Eigen::VectorXd>> tested_;
  SimulatedAnnealing::Energy energy_of_;
  SimulatedAnnealing::Legal legal_now_;
};

}  // namespace eigengrasp::detail
