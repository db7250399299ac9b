// FCL's one translation unit (its headers cost about 3.4 s to compile).
#include "eigengrasp/reach/collision_world.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>

#include <atomic>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_simplify.hpp"

namespace eigengrasp {

namespace {
using Geom = std::shared_ptr<fcl::CollisionGeometryd>;

Geom bvhOf(const Mesh& mesh) {
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> ps(mesh.vertices().begin(), mesh.vertices().end());
  std::vector<fcl::Triangle> ts;
  ts.reserve(mesh.faces().size());
  for (const auto& f : mesh.faces()) ts.emplace_back(static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[1]), static_cast<std::size_t>(f[2]));
  bvh->beginModel(static_cast<int>(ts.size()), static_cast<int>(ps.size()));
  bvh->addSubModel(ps, ts);
  bvh->endModel();
  bvh->computeLocalAABB();
  return bvh;
}

// A sphere around a mesh's vertices (centre of its box, radius to the farthest vertex).
std::pair<Vec3, double> sphereOf(const Mesh& mesh) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : mesh.vertices()) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Vec3 c = 0.5 * (lo + hi);
  double r = 0.0;
  for (const Vec3& v : mesh.vertices()) r = std::max(r, (v - c).norm());
  return {c, r};
}
}  // namespace

struct CollisionWorld::Impl {
  struct Part {  // one collision shape of a robot link
    int link;
    Transform T_link_geom;
    Geom geom;
    Vec3 centre;  // bounding sphere, geometry frame
    double radius;
  };
  struct Object {
    std::string name;
    Transform T_base;
    Geom geom;
    Vec3 centre;  // bounding sphere, base frame
    double radius;
    std::shared_ptr<const Mesh> mesh;  // kept alive (null for a box)
  };
  std::vector<Part> parts;
  std::vector<std::pair<int, int>> self_pairs;  // parts checked against each other
  std::vector<Object> objects;
  mutable std::atomic<long> checks{0};
  Impl() = default;
  Impl(const Impl& o) : parts(o.parts), self_pairs(o.self_pairs), objects(o.objects) {}  // a copy's checks start at 0
};

CollisionWorld::CollisionWorld(std::shared_ptr<const ArmModel> arm) : arm_(std::move(arm)), impl_(std::make_unique<Impl>()) {
  if (!arm_) throw Error(ErrorCode::InvalidArgument, "collision world", "no arm");
  const KinematicTree& tree = arm_->tree();
  for (std::size_t l = 0; l < tree.links().size(); ++l)
    for (const Geometry& g : tree.links()[l].collisions) {
      if (!g.mesh || g.mesh->faces().empty()) continue;
      const auto [c, r] = sphereOf(*g.mesh);
      impl_->parts.push_back({static_cast<int>(l), g.T_link_geometry, bvhOf(*g.mesh), c, r});
    }
  for (std::size_t a = 0; a < impl_->parts.size(); ++a)
    for (std::size_t b = a + 1; b < impl_->parts.size(); ++b) {
      const int la = impl_->parts[a].link, lb = impl_->parts[b].link;
      if (la != lb && !arm_->pairDisabled(la, lb)) impl_->self_pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
    }
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(const CollisionWorld& o) : arm_(o.arm_), impl_(std::make_unique<Impl>(*o.impl_)) {}
CollisionWorld& CollisionWorld::operator=(const CollisionWorld& o) {
  if (this != &o) arm_ = o.arm_, impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

int CollisionWorld::addBox(const std::string& name, const Vec3& size, const Transform& T) {
  if (!(size.array() > 0).all() || !size.allFinite()) throw Error(ErrorCode::InvalidArgument, "collision world", "box '" + name + "': the size must be positive");
  if (objectIndex(name) >= 0) throw Error(ErrorCode::InvalidArgument, "collision world", "a second object named '" + name + "'");
  if (!T.matrix().allFinite()) throw Error(ErrorCode::InvalidArgument, "collision world", "box '" + name + "': the pose is not finite");
  impl_->objects.push_back({name, T, std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()), T.translation(), 0.5 * size.norm(), nullptr});
  return numObjects() - 1;
}

int CollisionWorld::addMesh(const std::string& name, std::shared_ptr<const Mesh> mesh, const Transform& T, double tolerance) {
  if (!mesh || mesh->faces().empty()) throw Error(ErrorCode::InvalidArgument, "collision world", "object '" + name + "': an empty mesh");
  if (objectIndex(name) >= 0) throw Error(ErrorCode::InvalidArgument, "collision world", "a second object named '" + name + "'");
  if (!T.matrix().allFinite()) throw Error(ErrorCode::InvalidArgument, "collision world", "object '" + name + "': the pose is not finite");
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    throw Error(ErrorCode::InvalidArgument, "collision world", "object '" + name + "': the simplification tolerance must be ≥ 0");
  const auto [c, r] = sphereOf(*mesh);
  // A YCB scan's 16k triangles take FCL ~70 ms to fit with OBBs; at 1 mm the mug keeps 7 % of them, and
  // its surface moves by 1.6 mm at most (tests/core/test_mesh.cpp).
  std::shared_ptr<const Mesh> checked = mesh;
  if (tolerance > 0.0 && mesh->numFaces() > kSimplifyAbove) checked = std::make_shared<const Mesh>(simplifyMesh(*mesh, tolerance, kSimplifyAbove / 4).mesh);
  impl_->objects.push_back({name, T, bvhOf(*checked), T * c, r, checked});
  return numObjects() - 1;
}

int CollisionWorld::objectIndex(const std::string& name) const {
  for (std::size_t i = 0; i < impl_->objects.size(); ++i)
    if (impl_->objects[i].name == name) return static_cast<int>(i);
  return -1;
}
const std::string& CollisionWorld::objectName(int i) const { return impl_->objects.at(static_cast<std::size_t>(i)).name; }
int CollisionWorld::numObjects() const { return static_cast<int>(impl_->objects.size()); }
long CollisionWorld::checks() const { return impl_->checks.load(std::memory_order_relaxed); }

namespace {
bool touch(const fcl::CollisionGeometryd* a, const Transform& Ta, const fcl::CollisionGeometryd* b, const Transform& Tb) {
  fcl::CollisionRequestd request;  // one contact is enough
  fcl::CollisionResultd result;
  return fcl::collide(a, Ta, b, Tb, request, result) > 0;
}
}  // namespace

CollisionWorld::Check CollisionWorld::check(const Eigen::VectorXd& q, KinematicData& data, int allowed) const {
  impl_->checks.fetch_add(1, std::memory_order_relaxed);
  const KinematicTree& tree = arm_->tree();
  tree.forwardKinematics(q, data);
  thread_local std::vector<Transform> T;
  thread_local std::vector<Vec3> centre;
  T.resize(impl_->parts.size());
  centre.resize(impl_->parts.size());
  for (std::size_t k = 0; k < impl_->parts.size(); ++k) {
    const auto& p = impl_->parts[k];
    T[k] = data.T_root_link[static_cast<std::size_t>(p.link)] * p.T_link_geom;
    centre[k] = T[k] * p.centre;
  }
  const auto& links = tree.links();
  for (std::size_t k = 0; k < impl_->parts.size(); ++k) {
    const auto& p = impl_->parts[k];
    for (std::size_t o = 0; o < impl_->objects.size(); ++o) {
      const auto& ob = impl_->objects[o];
      if (static_cast<int>(o) == allowed && arm_->isHandLink(p.link)) continue;
      if ((centre[k] - ob.centre).norm() > p.radius + ob.radius) continue;
      if (touch(p.geom.get(), T[k], ob.geom.get(), ob.T_base)) return {false, links[static_cast<std::size_t>(p.link)].name + " – " + ob.name};
    }
  }
  for (const auto& [a, b] : impl_->self_pairs) {
    const auto &pa = impl_->parts[static_cast<std::size_t>(a)], &pb = impl_->parts[static_cast<std::size_t>(b)];
    if ((centre[static_cast<std::size_t>(a)] - centre[static_cast<std::size_t>(b)]).norm() > pa.radius + pb.radius) continue;
    if (touch(pa.geom.get(), T[static_cast<std::size_t>(a)], pb.geom.get(), T[static_cast<std::size_t>(b)]))
      return {false, links[static_cast<std::size_t>(pa.link)].name + " – " + links[static_cast<std::size_t>(pb.link)].name};
  }
  return {};
}

// Every pair, without check()'s bounding-sphere cull or its early return: the plain reference that the
// fast check is tested against, and the full list for a reason.
std::vector<std::string> CollisionWorld::collisions(const Eigen::VectorXd& q, int allowed) const {
  const KinematicTree& tree = arm_->tree();
  KinematicData data = tree.makeData();
  tree.forwardKinematics(q, data);
  std::vector<std::string> out;
  auto Tof = [&](const Impl::Part& p) { return data.T_root_link[static_cast<std::size_t>(p.link)] * p.T_link_geom; };
  const auto& links = tree.links();
  for (const auto& p : impl_->parts)
    for (std::size_t o = 0; o < impl_->objects.size(); ++o) {
      if (static_cast<int>(o) == allowed && arm_->isHandLink(p.link)) continue;
      if (touch(p.geom.get(), Tof(p), impl_->objects[o].geom.get(), impl_->objects[o].T_base))
        out.push_back(links[static_cast<std::size_t>(p.link)].name + " – " + impl_->objects[o].name);
    }
  for (const auto& [a, b] : impl_->self_pairs) {
    const auto &pa = impl_->parts[static_cast<std::size_t>(a)], &pb = impl_->parts[static_cast<std::size_t>(b)];
    if (touch(pa.geom.get(), Tof(pa), pb.geom.get(), Tof(pb)))
      out.push_back(links[static_cast<std::size_t>(pa.link)].name + " – " + links[static_cast<std::size_t>(pb.link)].name);
  }
  return out;
}

}  // namespace eigengrasp
