#pragma once
/// \file collision_world.hpp
/// The arm + hand against a static world (the table, the localized objects) and against itself, with
/// FCL (OBBRSS bounding-volume trees on the collision meshes; bounding spheres first). FCL stays inside
/// reach/src. The world is immutable once built; a query's only mutable state is the caller's
/// KinematicData, so one world serves many threads.
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/reach/arm_model.hpp"

namespace eigengrasp {

class CollisionWorld {
public:
  explicit CollisionWorld(std::shared_ptr<const ArmModel> arm);
  ~CollisionWorld();
  /// A copy shares the robot's and the objects' bounding-volume trees (immutable): it fits nothing again,
  /// so a world of the arm alone, built once, is the start of every scene's world (ReachScene::world).
  CollisionWorld(const CollisionWorld& other);
  CollisionWorld& operator=(const CollisionWorld& other);
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;

  /// Adds a box (full extents, m) or a mesh at a pose in the arm's base frame; returns its index.
  /// Names must be unique. Throws InvalidArgument for a bad size, an empty mesh or a duplicate name.
  int addBox(const std::string& name, const Vec3& size, const Transform& T_base_box);
  /// A mesh of more than kSimplifyAbove triangles is checked as its simplification to about `tolerance`
  /// (m; meshoptimizer's estimate, up to 1.6× it measured on the mug; 0 keeps every triangle): the hand
  /// and arm may come that much closer, or stop that much sooner.
  int addMesh(const std::string& name, std::shared_ptr<const Mesh> mesh, const Transform& T_base_mesh, double tolerance = 0.001);
  static constexpr std::size_t kSimplifyAbove = 2000;
  int objectIndex(const std::string& name) const;  ///< -1 if absent
  const std::string& objectName(int index) const;
  int numObjects() const;
  const ArmModel& arm() const { return *arm_; }
  std::shared_ptr<const ArmModel> armPtr() const { return arm_; }

  struct Check {
    bool valid = true;
    std::string what;  ///< the first colliding pair, e.g. "panda_link5 – table" (empty when valid)
  };
  /// Is q free of collision? World objects against every robot link, and robot links against each other
  /// except the arm's disabled pairs. `allowed_object` (≥ 0) may touch the hand's links (a grasp).
  Check check(const Eigen::VectorXd& q, KinematicData& data, int allowed_object = -1) const;
  bool isValid(const Eigen::VectorXd& q, KinematicData& data, int allowed_object = -1) const { return check(q, data, allowed_object).valid; }
  /// Every colliding pair at q (for reasons and diagnostics; every pair tested, no cull: slower than check).
  std::vector<std::string> collisions(const Eigen::VectorXd& q, int allowed_object = -1) const;

  /// Counts of the checks made so far (all threads), for benchmarks.
  long checks() const;

private:
  struct Impl;
  std::shared_ptr<const ArmModel> arm_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eigengrasp
