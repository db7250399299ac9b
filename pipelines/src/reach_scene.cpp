// ReachScene's builders and the glue between the planner and the reach: the table (from a segmented
// plane, and as the planner's support plane), the approach test and the goals it passes on.
#include "eigengrasp/pipelines/reach_scene.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"

namespace eigengrasp {

SceneObject tableFromPlane(const Vec3& normal, double d, const std::vector<Vec3>& points, const Transform& T_base_cloud,
                           double band, double thickness, double margin) {
  if (!normal.allFinite() || !(normal.norm() > 0) || !std::isfinite(d))
    throw Error(ErrorCode::InvalidArgument, "table", "the plane is not finite");
  if (!(band > 0) || !(thickness > 0) || !(margin >= 0))
    throw Error(ErrorCode::InvalidArgument, "table", "band and thickness must be positive, margin not negative");
  const Vec3 n = normal.normalized();
  const double dn = d / normal.norm();
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> on;
  for (const Vec3& p : points)
    if (std::abs(n.dot(p) + dn) <= band) on.emplace_back(e1.dot(p), e2.dot(p));
  if (on.size() < 3) throw Error(ErrorCode::InvalidArgument, "table", "fewer than 3 points on the plane");
  // Principal directions of the table points in the plane, then their extent along them.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : on) mean += q;
  mean /= static_cast<double>(on.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& q : on) cov += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d a = eig.eigenvectors().col(1), b = eig.eigenvectors().col(0);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& q : on) {
    const Eigen::Vector2d c((q - mean).dot(a), (q - mean).dot(b));
    lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  }
  const Eigen::Vector2d mid2 = mean + a * 0.5 * (lo.x() + hi.x()) + b * 0.5 * (lo.y() + hi.y());
  const Vec3 ax = a.x() * e1 + a.y() * e2, ay = n.cross(ax);
  const Vec3 top_centre = mid2.x() * e1 + mid2.y() * e2 - dn * n;  // on the plane
  Mat3 R;
  R << ax, ay, n;
  SceneObject t;
  t.name = "table";
  t.box = true;
  t.size = Vec3(hi.x() - lo.x() + 2 * margin, hi.y() - lo.y() + 2 * margin, thickness);
  t.mesh = std::make_shared<const Mesh>(makeBox(t.size));
  t.T_base_object = T_base_cloud * makeTransform(top_centre - 0.5 * thickness * n, R);
  return t;
}

std::vector<std::string> dofNames(const ArmModel& arm) {
  std::vector<std::string> names;
  for (int d = 0; d < arm.tree().numDofs(); ++d) names.push_back(arm.tree().dofName(d));
  return names;
}

CollisionWorld ReachScene::world() const {
  return world(CollisionWorld(arm));
}

CollisionWorld ReachScene::world(CollisionWorld w) const {
  if (w.armPtr() != arm) throw Error(ErrorCode::InvalidArgument, "reach scene", "the robot's world is of another arm");
  for (const auto& o : objects) {
    if (o.box)
      w.addBox(o.name, o.size, o.T_base_object);
    else
      w.addMesh(o.name, o.mesh, o.T_base_object);
  }
  return w;
}

const SceneObject& ReachScene::targetObject() const {
  for (const auto& o : objects)
    if (o.name == target) return o;
  throw Error(ErrorCode::InvalidArgument, "scene", "no target '" + target + "'");
}

SupportPlane supportPlane(const Transform& T_world_object, const Vec3& up, const Vec3& point) {
  const Transform T_object_world = T_world_object.inverse();
  const Vec3 n = T_object_world.linear() * up;
  return {n, n.dot(T_object_world * point)};
}

std::optional<SupportPlane> tableSupport(const ReachScene& scene) {
  const SceneObject* t = scene.table();
  if (!t || !t->box) return std::nullopt;  // a mesh table is left to the reach's collision checks
  return supportPlane(scene.T_world_target(), t->T_base_object.linear().col(2),
                      t->T_base_object * Vec3(0.0, 0.0, 0.5 * t->size.z()));
}

ApproachCone approachConeFrom(const ReachScene& scene, const double half_angle) {
  if (!(half_angle > 0.0 && half_angle <= std::numbers::pi))
    throw Error(ErrorCode::InvalidArgument, "approach cone", "the half angle must be in (0, π] rad");
  const Transform T = scene.T_world_target();
  const Vec3 line = T * scene.targetObject().mesh->centerOfMass() - scene.arm->shoulder();
  // A target at the shoulder itself has no side: every direction.
  if (!(line.norm() > 1e-6)) return {Vec3::UnitZ(), std::numbers::pi};
  return {T.linear().transpose() * line.normalized(), half_angle};
}

std::function<GraspVerdict(const PlannedGrasp&)> approachTest(std::shared_ptr<const CollisionWorld> world,
                                                              const ReachScene& scene, const ReachOptions& options) {
  if (!world) throw Error(ErrorCode::InvalidArgument, "approach test", "no collision world");
  validateReachOptions(options, "reach");
  const int target = world->objectIndex(scene.target);
  return [world = std::move(world), start = scene.start, T = scene.T_world_target(), target,
          options](const PlannedGrasp& g) {
    auto r = std::make_shared<const ReachResult>(planApproach(
        *world, start, {T * g.T_object_palm, g.pre_grasp, g.posture, g.squeeze.posture, nullptr}, target, options));
    return r->ok() ? GraspVerdict::kept(std::shared_ptr<const ReachResult>(r)) : GraspVerdict::dropped(r->reason);
  };
}

ReachGoal reachGoal(const ReachScene& scene, const PlannedGrasp& g) {
  ReachGoal goal{scene.T_world_target() * g.T_object_palm, g.pre_grasp, g.posture, g.squeeze.posture, nullptr};
  if (const auto* a = std::any_cast<std::shared_ptr<const ReachResult>>(&g.accepted)) goal.approach = *a;
  return goal;
}

std::vector<ReachGoal> reachGoals(const ReachScene& scene, const PlannedGrasps& planned) {
  std::vector<ReachGoal> goals;
  for (std::size_t k = 0; k < planned.size(); ++k)
    goals.push_back({scene.T_world_target() * planned.T_object_palm[k], planned.pre_grasp[k], planned.grasp[k],
                     k < planned.squeeze.size() ? planned.squeeze[k] : Eigen::VectorXd(), nullptr});
  return goals;
}

ReachScene ReachScene::fromLocalized(std::shared_ptr<const ArmModel> arm, const std::vector<LocalizedObject>& objects,
                                     const Transform& T_world_camera, const std::optional<SceneObject>& table,
                                     const std::string& target) {
  if (!arm) throw Error(ErrorCode::InvalidArgument, "reach scene", "no arm");
  ReachScene s;
  s.arm = std::move(arm);
  if (table) s.objects.push_back(*table);
  for (const auto& o : objects) {
    if (!o.mesh) throw Error(ErrorCode::InvalidArgument, "reach scene", "object '" + o.name + "' has no mesh");
    s.objects.push_back({o.name, o.mesh, false, Vec3::Zero(), T_world_camera * o.T_camera_object});
  }
  s.target = target;
  s.targetObject();  // throws for an unknown target
  s.start = s.arm->home();
  return s;
}

ReachScene ReachScene::objectOnTable(std::shared_ptr<const ArmModel> arm, const std::string& name,
                                     std::shared_ptr<const Mesh> mesh, const Vec3& place, double yaw,
                                     const Vec3& table_size, const Vec3& table_offset) {
  if (!arm || !mesh || mesh->vertices().empty())
    throw Error(ErrorCode::InvalidArgument, "reach scene", "an arm and a non-empty mesh are needed");
  if (!place.allFinite() || !std::isfinite(yaw) || !(table_size.array() > 0).all() || !table_offset.allFinite())
    throw Error(ErrorCode::InvalidArgument, "reach scene",
                "the place, yaw and table must be finite (the table's size positive)");
  const Mat3 R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  double low = std::numeric_limits<double>::infinity();
  for (const Vec3& v : mesh->vertices()) low = std::min(low, (R * v).z());
  ReachScene s;
  s.arm = std::move(arm);
  SceneObject t{"table", std::make_shared<const Mesh>(makeBox(table_size)), true, table_size,
                makeTransform(place + table_offset - Vec3(0, 0, 0.5 * table_size.z() + 0.001), Mat3::Identity())};
  s.objects.push_back(std::move(t));
  s.objects.push_back({name, std::move(mesh), false, Vec3::Zero(), makeTransform(place - Vec3(0, 0, low), R)});
  s.target = name;
  s.start = s.arm->home();
  return s;
}

const SceneObject* ReachScene::table() const {
  for (const auto& o : objects)
    if (o.name == "table") return &o;
  return nullptr;
}

}  // namespace eigengrasp
