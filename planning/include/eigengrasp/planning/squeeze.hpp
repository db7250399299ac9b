#pragma once
/// \file squeeze.hpp
/// A grasp's squeeze: the servo targets that press the object once the fingers touch it, and the
/// contact forces it was made from (docs/SIMULATION.md, "The squeeze"). On DexGraspBench's protocol the
/// squeeze is most of the grasp: position servos at contact press with no force, and a grasp without a
/// squeeze drops under the first push.
///
/// The force plan (SqueezeRecipe::Forces): the contact forces f = s·f_grip, where f_grip are the
/// contacts' balanced internal forces (balancedContactForces, inside every friction cone at the plan's
/// μ) and s is the least grip for which each of the protocol's six pushes (±x, ±y, ±z at the object's
/// centre, `push_force` N) is resisted inside every cone: under push w the contacts share the load as
/// the least-norm forces that cancel it, Δf = −G⁺w (the classical internal-force plus particular
/// solution), and s·f_grip + Δf must stay in every cone. The forces become servo offsets through the
/// contact Jacobians and the servos' stiffness, Δq = K⁻¹ Jᵀ f (Dexonomy's recipe), clamped to the
/// joint limits. The report gives the margin: the largest push the planned forces resist at the test's μ.
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/core/transform.hpp"
#include "eigengrasp/hand/auto_grasp.hpp"
#include "eigengrasp/hand/hand_model.hpp"
#include "eigengrasp/hand/self_collision.hpp"

namespace eigengrasp {

/// How a squeeze posture is made.
enum class SqueezeRecipe {
  Forces,    ///< the force plan above: Δq = K⁻¹ Jᵀ f, f resisting the six pushes plus the grip
  Balanced,  ///< the balanced internal forces through Jᵀ, scaled so the joint that moves most moves `squeeze` rad
  Closing,   ///< the grasp closed `squeeze` further along the hand's closing direction
  Normals,   ///< each contact moved `squeeze_depth` into the object along its normal (damped least squares)
  Bodex,     ///< BODex's 2·q_grasp − q_pregrasp on the posture joints
  Scaled,    ///< DexGraspNet's and FRoGGeR's baselines: 1.1·q_grasp (`scale`)
  Given,     ///< the grasp's own (a grasps file's squeeze, DexGraspBench's squeeze_qpos)
};
const char* toString(SqueezeRecipe recipe);
/// "forces", "balanced", "closing", "normals", "bodex", "scaled" or "given"; nullopt otherwise.
std::optional<SqueezeRecipe> parseSqueezeRecipe(const std::string& text);
/// The same, throwing InvalidArgument naming `where` (a flag, a key) for any other text, or for Given
/// unless `allow_given`.
SqueezeRecipe requireSqueezeRecipe(const std::string& text, const std::string& where, bool allow_given = false);

/// Why a force plan is what it is.
enum class ForcePlanStatus {
  Planned,     ///< the forces resist every push inside every cone at the plan's μ
  Unresisted,  ///< no grip resists some push inside the cones (the contacts cannot oppose it): the grip is the cap's
  /// The contacts have no forces inside the plan's cones that cancel each other (a net wrench above 5 %
  /// of the grip): the grip itself pushes the object, whatever it resists.
  Unbalanced,
  NoContacts,  ///< the grasp has no contacts: the squeeze is along the closing direction
  NotUsed,     ///< the recipe plans no forces (closing, bodex, scaled, given)
};
const char* toString(ForcePlanStatus status);

struct SqueezeOptions {
  /// Balanced by default: over YCB it holds the most (docs/PERFORMANCE.md, "Squeeze recipes").
  SqueezeRecipe recipe = SqueezeRecipe::Balanced;
  double kp = 5.0;                ///< a revolute servo's stiffness, N·m/rad (DexGraspBench)
  double prismatic_kp = 500.0;    ///< a prismatic servo's, N/m
  double prismatic_scale = 0.05;  ///< m of a prismatic joint per rad of `squeeze` and `max_offset`
  double test_friction = 0.6;     ///< the world's μ: the margin is reported at it
  double plan_friction = 0.3;     ///< the cones the forces are planned in (a margin below test_friction)
  int cone_edges = 8;
  double push_force = 1.0;  ///< N: the protocol's push (10 × 0.1 kg)
  /// The grip is this many times the least that resists every push: the servos press through soft
  /// contacts and a moving object, so the forces they reach fall short of their targets' (measured:
  /// docs/PERFORMANCE.md).
  double safety = 2.0;
  double min_grip = 0.5;        ///< N: the least total normal force of the grip
  double max_offset = 0.6;      ///< rad: no servo target further than this from the grasp (Forces)
  double squeeze = 0.2;         ///< rad: Balanced's and Closing's largest offset
  double squeeze_depth = 0.02;  ///< m: Normals
  double scale = 1.1;           ///< Scaled
  /// The pre-grasp: the grasp opened this much along the closing direction (rad at the joint that
  /// closes fastest), so the fingers meet the object together.
  double pre_open = 0.1;
};

/// A grasp's squeeze, and the forces behind it.
struct SqueezePlan {
  Eigen::VectorXd pre_grasp;  ///< where the closing starts: the input's, else the grasp opened by pre_open
  Eigen::VectorXd posture;    ///< the squeeze's servo targets (posture joints), within the joint limits
  SqueezeRecipe recipe = SqueezeRecipe::Closing;  ///< how it was made (Closing when the recipe had no contacts to use)
  ForcePlanStatus status = ForcePlanStatus::NotUsed;
  std::vector<Vec3> forces;  ///< per contact, the force the hand applies (object frame), N (Forces, Balanced)
  Eigen::VectorXd torques;   ///< per posture joint, K·(squeeze − grasp): N·m (N for a prismatic joint)
  double grip = 0.0;         ///< N: the planned forces' total normal force
  /// N: the largest push along ±x, ±y, ±z at the object's centre that the planned forces resist inside
  /// every cone at test_friction (0 without forces).
  double margin = 0.0;
  bool clamped = false;  ///< a joint limit or max_offset cut the offsets
};

/// A grasp for the squeeze: the palm, the touching posture, its pre-grasp (Bodex), its contacts.
struct SqueezeInput {
  Transform T_object_palm{Transform::Identity()};
  Eigen::VectorXd grasp;
  Eigen::VectorXd pre_grasp;           ///< where the closing starts (empty: the grasp opened by pre_open)
  std::vector<GraspContact> contacts;  ///< object frame
  Vec3 center{Vec3::Zero()};           ///< the object's centre of mass (object frame): where the pushes act
  double radius = 0.05;                ///< m: the torque scale (the object's size)
};

/// Each posture joint's servo stiffness: kp (prismatic_kp) × Σ multiplier² over the joints it drives.
Eigen::VectorXd servoStiffness(const HandModel& hand, double kp, double prismatic_kp);

/// The grasp opened `pre_open` along the hand's closing direction (rad at the joint that closes
/// fastest; a prismatic joint's metres count at prismatic_scale m per rad), within the joint limits.
Eigen::VectorXd openedPosture(const HandModel& hand, const Eigen::VectorXd& grasp, double pre_open,
                              double prismatic_scale);

/// The squeeze of a grasp by `options.recipe` (Given is not planned: it throws InvalidArgument).
/// Throws InvalidArgument for a posture that does not fit the hand or a contact on no link.
SqueezePlan planSqueeze(const HandModel& hand, const SqueezeInput& grasp, const SqueezeOptions& options = {});

/// No finger into another: where the squeeze's targets drive a tested pair of links into each other
/// (SelfCollision), the joints that move one link of the pair go back towards the grasp until the pair
/// is free (SelfCollision::openApart, per pair). Their torques shrink with their offsets, and `clamped`
/// is set. `state` is scratch (any HandState of the hand). Returns false, leaving the grasp as the
/// squeeze, when the hand cannot be freed that way.
bool separateSqueeze(SqueezePlan& plan, const Eigen::VectorXd& grasp, const SelfCollision& self_collision,
                     const HandScene& scene, HandState& state);

/// The largest push along ±x, ±y, ±z at `center` that `forces` resist inside every cone at `mu`, N
/// (load shared by −G⁺w over the contacts that press).
double forcePlanMargin(const std::vector<GraspContact>& contacts, const std::vector<Vec3>& forces, double mu,
                       const Vec3& center, double radius);

}  // namespace eigengrasp
