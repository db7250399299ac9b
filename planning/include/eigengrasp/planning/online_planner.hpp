#pragma once
/// \file online_planner.hpp
/// Shared control on-line (paper section IV): an operator's partial, noisy intent streams in; the chains
/// keep annealing, and each new intent refines their search (the values are held into its trust
/// regions, the schedule goes on), so a stream at any rate keeps getting answers. Every new form-closure
/// grasp that answers the current intent is reported the moment it is found, tagged with that intent;
/// grasps found for earlier intents (the last 64) answer a new one at once when they lie in its trust
/// regions, as GraspIt!'s on-line planner re-sorts its solutions by the operator's current hand. Every
/// intent ends with exactly one of Done, GaveUp or Superseded.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp {

/// One operator update. Values it carries replace the previous targets of those variables; confidences
/// it carries replace theirs; everything else stays as the last intent left it.
struct OperatorIntent {
  std::uint64_t sequence = 0;  ///< strictly increasing; an older or repeated one is refused
  double timestamp = 0.0;      ///< s, on the sender's clock (for replay; never compared with ours)
  std::optional<Transform> T_object_palm;     ///< wrist (palm) pose in the object frame, m
  std::optional<Eigen::VectorXd> amplitudes;  ///< eigengrasp amplitudes a₁…a_b
  std::optional<Eigen::VectorXd> posture;     ///< full posture (the hand's posture joints, rad), projected onto the subspace
  /// σ ∈ [0, 1] by variable name ("a1", "x", "theta", "roll", …). A variable this intent gives a value
  /// for but no σ gets `confidence_all`.
  std::map<std::string, double> confidence;
  double confidence_all = 0.5;
  bool clear = false;  ///< drop every earlier target first
};

struct OnlineOptions {
  PlannerOptions planner;           ///< threads, energy, annealing, closing …; max_grasps is per intent
  double intent_budget = 10.0;      ///< s: give up on an intent with no grasp after this (the paper's 10 s)
  /// A wrist pose is read as an approach, as GraspIt!'s on-line planner searches the approach distance
  /// freely: when the palm's approach ray meets the object farther than `approach_standoff` ahead, the
  /// position target slides along it to that standoff before the surface (orientation unchanged). An
  /// operator still reaching then gets grasps at the end of the reach. Off: the position as given.
  bool slide_along_approach = true;
  double approach_standoff = 0.01;  ///< m
};

/// What the planner reports.
struct OnlineEvent {
  enum class Type {
    Grasp,   ///< a new form-closure grasp for `intent`
    GaveUp,  ///< no grasp for `intent` within the budget
    Done,    ///< `intent` got its max_grasps, or its budget ran out after some grasps: the chains idle
    Superseded,  ///< a newer intent replaced `intent` before it was done (its last event)
  };
  Type type = Type::Grasp;
  std::uint64_t intent = 0;
  double latency = 0.0;  ///< s from the intent's arrival (submit) to this event
  PlannedGrasp grasp;    ///< Grasp only; time_found is since the intent's arrival
  int grasps = 0;        ///< grasps reported for this intent so far
  std::string reason;
};
const char* toString(OnlineEvent::Type type);

class OnlinePlanner {
public:
  /// Builds the scene and starts the chains, at first with no target (intent 0). `on_event` is called
  /// from the planner's threads, one call at a time.
  OnlinePlanner(const HandModel& hand, std::shared_ptr<const Mesh> object, OnlineOptions options,
                std::function<void(const OnlineEvent&)> on_event);
  ~OnlinePlanner();  ///< stops and joins the chains
  OnlinePlanner(const OnlinePlanner&) = delete;
  OnlinePlanner& operator=(const OnlinePlanner&) = delete;

  /// Applies an intent; the chains take it at their next step. Throws Error(InvalidArgument) with the
  /// reason (out of order, NaN, out of range, unknown variable, σ ∉ [0, 1], wrong sizes), and then nothing
  /// changes: the caller reports it and goes on.
  void submit(const OperatorIntent& intent);
  /// True when the current intent is finished and its Done or GaveUp event has been delivered; the chains idle.
  bool idle() const;
  /// Blocks until idle() or `timeout_s` has passed; returns idle().
  bool waitIdle(double timeout_s) const;
  void stop();

  const GraspSearchSpace& searchSpace() const;
  std::uint64_t currentIntent() const;
  long steps() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eigengrasp
