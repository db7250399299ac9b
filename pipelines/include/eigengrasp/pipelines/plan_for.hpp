#pragma once
/// \file plan_for.hpp
/// What a plan is for, as one choice instead of three flags found and combined by hand. A grasp planned
/// for physics must hold in the simulation (docs/SIMULATION.md): its contacts close with the world's
/// friction (μ 0.6), it is planned on the shape the simulation touches (the convex decomposition), and
/// it is kept only when it resists the test (ε ≥ 0.05; for a parallel jaw, whose two pads give a small ε
/// on any long object, ε ≥ 0.02: docs/PERFORMANCE.md, "Planning for physics").
/// `run` and `eval` plan for physics by default; `plan --for-physics` does.
#include <memory>
#include <optional>
#include <string>

#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/hand/hand_model.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/simulation/convex_decomposition.hpp"

namespace eigengrasp {

enum class PlanFor {
  Geometry,  ///< the hand file's frictions on the mesh, every force-closure grasp (the paper's planner)
  Physics,   ///< the simulation's friction on its shape, grasps that resist its test
};
const char* toString(PlanFor p);                               ///< "geometry", "physics"
std::optional<PlanFor> parsePlanFor(const std::string& text);  ///< nullopt for any other text

/// The planner's settings for a purpose and a hand.
struct PlanProfile {
  double closure_friction = 0.0;  ///< PlannerOptions::closure_friction
  double min_epsilon = 0.0;       ///< PlannerOptions::min_epsilon
  double min_margin = 0.0;        ///< PlannerOptions::min_margin, N
  PlanOn plan_on = PlanOn::Mesh;
};
PlanProfile planProfile(PlanFor purpose, const HandModel& hand);

/// A profile's overrides, each where given (a flag or a key the user set).
struct PlanProfileOverrides {
  std::optional<double> closure_friction, min_epsilon, min_margin;
  std::optional<PlanOn> plan_on;
};
PlanProfile planProfile(PlanFor purpose, const HandModel& hand, const PlanProfileOverrides& overrides);

/// Sets the planner's closure requirements from the profile (not plan_on: that is the object's shape).
void applyPlanProfile(const PlanProfile& profile, PlannerOptions& options);

/// What planning needs of an object, made once: the shape to plan on (the mesh, or its convex
/// decomposition as one mesh), and the decomposition itself (through the cache on disk) when it is
/// planned on or when `simulate` (the simulation that validates the grasps collides it).
struct PlanningObject {
  std::shared_ptr<const Mesh> shape;
  std::optional<ConvexDecomposition> pieces;
};
PlanningObject planningObject(std::shared_ptr<const Mesh> mesh, PlanOn on, bool simulate);
/// The shape alone.
std::shared_ptr<const Mesh> planningShape(std::shared_ptr<const Mesh> mesh, PlanOn on);

}  // namespace eigengrasp
