#include "eigengrasp/pipelines/plan_for.hpp"

namespace eigengrasp {

const char* toString(PlanFor p) {
  return p == PlanFor::Physics ? "physics" : "geometry";
}

std::optional<PlanFor> parsePlanFor(const std::string& text) {
  if (text == "physics") return PlanFor::Physics;
  if (text == "geometry") return PlanFor::Geometry;
  return std::nullopt;
}

PlanProfile planProfile(PlanFor purpose, const HandModel& hand) {
  PlanProfile p;
  if (purpose == PlanFor::Geometry) return p;
  p.closure_friction = 0.6;  // SimSettings::friction: the world's
  p.plan_on = PlanOn::Hulls;
  // ε is normalised by the object's radius, and two opposed pads resist a torque about their line only
  // by the pads' own torsion: on a long object a jaw's grasps that hold have ε of 0.01–0.03. ε ≥ 0.05
  // left the jaws a grasp on 11 of 24 YCB objects; 0.02 keeps one on 91–95 % of those that fit and
  // drops most that slip (docs/PERFORMANCE.md, "Planning for physics").
  p.min_epsilon = hand.jawPairs().empty() ? 0.05 : 0.02;
  return p;
}

PlanProfile planProfile(PlanFor purpose, const HandModel& hand, const PlanProfileOverrides& o) {
  PlanProfile p = planProfile(purpose, hand);
  if (o.closure_friction) p.closure_friction = *o.closure_friction;
  if (o.min_epsilon) p.min_epsilon = *o.min_epsilon;
  if (o.min_margin) p.min_margin = *o.min_margin;
  if (o.plan_on) p.plan_on = *o.plan_on;
  return p;
}

void applyPlanProfile(const PlanProfile& profile, PlannerOptions& options) {
  options.closure_friction = profile.closure_friction;
  options.min_epsilon = profile.min_epsilon;
  options.min_margin = profile.min_margin;
}

PlanningObject planningObject(std::shared_ptr<const Mesh> mesh, PlanOn on, bool simulate) {
  PlanningObject o{mesh, std::nullopt};
  if (!mesh) return o;
  if (on == PlanOn::Hulls || simulate) o.pieces = decomposeConvexCached(*mesh);
  if (on == PlanOn::Hulls) o.shape = std::make_shared<const Mesh>(simulatedShape(*o.pieces));
  return o;
}

std::shared_ptr<const Mesh> planningShape(std::shared_ptr<const Mesh> mesh, PlanOn on) {
  return planningObject(std::move(mesh), on, false).shape;
}

}  // namespace eigengrasp
