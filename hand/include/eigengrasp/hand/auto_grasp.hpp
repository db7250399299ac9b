#pragma once
/// \file auto_grasp.hpp
/// Closing the hand to contact (GraspIt!'s autoGrasp) by conservative advancement on Embree distances.
#include <string>
#include <vector>

#include "eigengrasp/hand/hand_scene.hpp"

namespace eigengrasp {

/// A contact between a link and the object.
struct GraspContact {
  int link = -1;
  Vec3 point{Vec3::Zero()};   ///< on the object surface, world frame, m
  Vec3 normal{Vec3::Zero()};  ///< object's outward surface normal there, world frame
  double distance = 0.0;      ///< link-to-object gap at rest, m (≤ contact_distance)
  double mu = 0.5;
  double torsion = 0.0;       ///< soft-finger torsional friction γ of the link, m (0: a point contact)
};

enum class AutoGraspStatus {
  Closed,             ///< every closing DOF stopped at a contact or a joint limit
  StartsInCollision,  ///< the hand already penetrated the object before closing
  IterationLimit,     ///< the budget ran out before every DOF stopped
};
const char* toString(AutoGraspStatus status);

struct AutoGraspOptions {
  double contact_distance = 0.002;  ///< a link touches when its gap falls below this, m
  /// A touching link reports each of its surface samples within contact_distance as a contact, merging
  /// those closer than this on the object (at most 4 per link), m.
  double contact_merge_distance = 0.005;
  double max_step = 0.15;           ///< largest joint change per iteration, rad (or m for prismatic)
  int max_iterations = 400;
  double friction = 0.5;            ///< μ reported with each contact (virtual contacts carry their own)
  /// Measure the final penetration exactly (AutoGraspResult::max_penetration); costs about one
  /// Scene::collide per link, so planners that close thousands of times leave it off.
  bool measure_penetration = false;
  /// Refuse a hand that already penetrates the object (penetratingLink). Callers that have just checked
  /// it, or moved the hand there by approachToContact from a checked pose, may skip it.
  bool check_start = true;
};

struct AutoGraspResult {
  AutoGraspStatus status = AutoGraspStatus::Closed;
  std::string reason;
  std::vector<GraspContact> contacts;  ///< 1–4 per touching link (its samples within the contact distance); 1 per soft link
  std::vector<bool> dof_at_limit;      ///< per tree DOF: stopped by its limit
  int iterations = 0;
  int distance_queries = 0;
  /// Deepest penetration of a link's collision mesh into the object after closing, measured exactly
  /// (Scene::collide) when AutoGraspOptions::measure_penetration is set; the closing itself works on
  /// surface samples, so this reports how well it did, m. −1 when not measured.
  double max_penetration = -1.0;
};

/// The first link whose collision mesh penetrates the object, or −1. Exact (Scene::collide), but only
/// for links whose surface samples come within their cover radius of the object.
int penetratingLink(const HandState& state, const HandScene& scene, int* distance_queries = nullptr);

struct ApproachResult {
  bool touched = false;   ///< a link came within the contact distance
  int link = -1;          ///< the link that touched first
  double distance = 0.0;  ///< how far the palm moved along its approach direction, m
  int distance_queries = 0;
};

/// Moves the whole hand along its approach direction (the approach frame's z axis) until a link comes
/// within `contact_distance` of the object or the palm has moved `max_distance` (GraspIt!'s
/// approachToContact). Conservative advancement on the links' surface samples, then an exact check
/// (penetratingLink) that backs the hand off by the contact distance, up to 5 times, or to its start if it
/// passed into the object between samples: a hand that starts clear ends clear. On return `state` holds
/// the final palm pose.
ApproachResult approachToContact(HandState& state, const HandScene& scene, double max_distance, double contact_distance = 0.002);

/// Closes the hand from its current configuration along the model's closing direction until each
/// moving link touches the object of `scene` or its joints reach their limits. `scene` must hold the
/// hand's collision meshes (HandScene::build with visual = false); it is only read (the link poses come
/// from `state`), so threads can share it. On return `state` holds the closed configuration.
AutoGraspResult autoGrasp(HandState& state, const HandScene& scene, const AutoGraspOptions& options = {});

/// Centres a gripper on the object. GraspIt!'s rule stops a closing DOF at its first touching link, so a
/// parallel jaw (one DOF driving fingers on separate branches) stops with one pad on the object and the
/// other in the air, unless the object sat exactly in the middle. A real gripper's wrist or object gives
/// way instead: this slides the palm against the touching pad's closing motion (so that pad keeps its
/// place as the jaws close further) by half the free pad's gap, and closes again, until every link with
/// a virtual contact that a stopped DOF moves touches, or `max_rounds` rounds. `closed` is autoGrasp's
/// result for `state`; it is returned as it is when no such free finger exists (every hand but a
/// gripper), else the last closing's result (if a slide would put the hand into the object, the last
/// clear closing's, with `state` back there). Bounded: max_rounds closings.
AutoGraspResult centerOnObject(HandState& state, const HandScene& scene, AutoGraspResult closed, const AutoGraspOptions& options = {},
                               int max_rounds = 6);

}  // namespace eigengrasp
