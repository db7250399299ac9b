#pragma once
/// \file grasp_simulation.hpp
/// Grasps tested in physics (MuJoCo), on DexGraspBench's protocol (docs/SIMULATION.md):
/// - the hand's root is a free body welded to a mocap body at the grasp's wrist pose; every joint the
///   posture drives is position-controlled (kp = 5); joints outside the posture are fixed at rest;
/// - the object is free, 0.1 kg, its collision shape a convex decomposition of its mesh;
/// - friction [0.6, 0.02], elliptic cones, condim 4, impratio 10, two no-slip iterations, 4 ms steps;
/// - the hand goes pre-grasp → grasp → squeeze (the grasp pressed further into the object by the joint
///   grasp's own squeeze, or SimSettings::squeeze_recipe's: eigengrasp/planning/squeeze.hpp), as two
///   stages, each by linear interpolation of the servo targets;
/// - force protocol: no gravity; 10 × mass N pushes the object along ±x, ±y, ±z in turn, each from the
///   state after the squeeze, for 2 s; it holds if the object stays within 5 cm and 15° of where it began;
/// - tabletop protocol: gravity on, the object on a table; after the squeeze the hand lifts 10 cm.
///
/// Model/Data as in Pinocchio: SimulationModel (one per hand and object, immutable, shared by threads)
/// and SimulationData (one per thread); simulateGrasp() is the free algorithm.
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/hand/hand_model.hpp"
#include "eigengrasp/planning/squeeze.hpp"
#include "eigengrasp/simulation/convex_decomposition.hpp"

namespace eigengrasp {

enum class SimProtocol { Force, Tabletop };
const char* toString(SimProtocol protocol);
/// "force" or "tabletop"; nullopt otherwise.
std::optional<SimProtocol> parseSimProtocol(const std::string& text);

/// The protocol's constants (DexGraspBench's force-closure settings by default). SI units.
struct SimSettings {
  SimProtocol protocol = SimProtocol::Force;
  double timestep = 0.004;           ///< s
  double friction = 0.6;             ///< sliding
  double torsional_friction = 0.02;  ///< m (MuJoCo's torsional coefficient)
  double impratio = 10.0;
  int noslip_iterations = 2;
  int solver_iterations = 100;  ///< MuJoCo's defaults
  double solver_tolerance = 1e-8;
  double kp = 5.0;  ///< position servo gain, N·m/rad (N/m for prismatic joints)
  /// Every hand joint's damping, N·m·s/rad (with the link masses' floors in the model, it keeps the
  /// kp = 5 servos on finger links of a few grams from ringing faster than the 4 ms step can follow).
  double joint_damping = 0.1;
  /// A prismatic joint's servo gain (N/m) and damping (N·s/m): a gripper's finger. The protocol's kp = 5
  /// is DexGraspBench's for the revolute joints of dexterous hands; 5 N/m would squeeze a parallel jaw's
  /// pads with 0.05 N. 500 N/m presses a pad 1 cm past contact with 5 N (Franka's hand grips with up to
  /// 70 N), critically damped on a finger of ~10 g.
  double prismatic_kp = 500.0;
  double prismatic_damping = 5.0;
  /// How far a prismatic posture joint moves for one radian of `squeeze` and `pre_open`, m/rad: 0.2 rad of
  /// squeeze moves a gripper's finger 1 cm.
  double prismatic_scale = 0.05;
  int max_hull_vertices = 64;    ///< per hand collision hull (convexHullLimited)
  double object_mass = 0.1;      ///< kg (the decomposition's density is scaled to it)
  double force_per_mass = 10.0;  ///< N/kg: the push is force_per_mass × object_mass
  int test_steps = 500;          ///< per direction (2 s at 4 ms)
  int approach_steps = 100;      ///< pre-grasp → grasp (DexGraspBench: 10 targets × 10 steps)
  int squeeze_steps = 100;       ///< grasp → squeeze
  int settle_steps = 0;          ///< at the squeeze, before the test
  /// How far the Balanced and Closing squeezes close beyond the grasp: the joint that moves most moves
  /// this much (rad; the others in proportion), clamped to the joint limits.
  double squeeze = 0.2;
  /// How the squeeze is made for a grasp that gives none of its own (SimGrasp::squeeze): planSqueeze's
  /// recipes (Given is refused). Forces and Balanced need the grasp's contacts; without them the squeeze
  /// is along the closing direction (SimResult::squeeze_recipe says which was used).
  SqueezeRecipe squeeze_recipe = SqueezeRecipe::Balanced;
  double plan_friction = 0.3;       ///< Forces: the cones the forces are planned in
  double squeeze_safety = 2.0;      ///< Forces: the grip over the least that resists every push
  double max_squeeze_offset = 0.6;  ///< Forces: rad, no servo target further from the grasp
  double squeeze_depth = 0.02;      ///< m (Normals; Barrett held best at 1–3 cm, docs/PERFORMANCE.md)
  /// The pre-grasp, unless the grasp gives its own: the grasp opened this much along the closing motion
  /// (rad at the fastest joint), so the fingers meet the object together, as DexGraspBench's pre-grasps
  /// are the grasp backed off a little, not a search's start.
  double pre_open = 0.1;
  double max_translation = 0.05;             ///< m
  double max_rotation = 0.2617993877991494;  ///< rad (15°)
  double max_penetration = 0.01;  ///< m: deeper at the pre-grasp posture fails before the test (DexGraspBench)
  int check_every = 10;           ///< steps between displacement checks (a direction stops at its first failure)
  /// A push also ends, held, once the object has settled: for this many checks running (5: 0.2 s) its speeds are
  /// below rest_speed (m/s) and rest_angular_speed (rad/s) and, doubled for the rest of the push, would
  /// leave it within half the bounds (soft contacts creep by a few mm/s under a steady push). 0: every
  /// push runs its full test_steps (bench/sim_held measures how often the two disagree).
  int rest_checks = 5;
  double rest_speed = 0.01;
  double rest_angular_speed = 0.05;
  // The tabletop protocol.
  double gravity = 9.81;      ///< m/s²
  double lift_height = 0.10;  ///< m
  int lift_steps = 250;
  int hold_steps = 250;
};

/// The squeeze's options for these settings (the servos' stiffness, the test's friction and push).
SqueezeOptions squeezeOptions(const SimSettings& settings);

/// A contact the planner found: on which link, where on the object and the object's outward normal
/// there (object frame). The squeeze along the normals pushes each one into the object.
struct SimContact {
  int link = -1;
  Vec3 point{Vec3::Zero()};
  Vec3 normal{Vec3::UnitZ()};
};

/// A grasp to test: the palm in the object's frame and its three postures (the hand's posture joints).
struct SimGrasp {
  Transform T_object_palm{Transform::Identity()};
  Eigen::VectorXd pre_grasp;         ///< where the fingers start; empty: the grasp opened by SimSettings::pre_open
  Eigen::VectorXd grasp;             ///< touching
  Eigen::VectorXd squeeze;           ///< the servo targets that press; empty: SimSettings::squeeze_recipe's
  std::vector<SimContact> contacts;  ///< for the Forces, Balanced and Normals squeezes
};

enum class SimOutcome {
  Held,         ///< every direction (force) or the lift (tabletop) kept the object within the bounds
  Slipped,      ///< a push moved the object beyond the bounds (failed_direction says which)
  Ejected,      ///< the closing itself (pre-grasp → grasp → squeeze) pushed the object beyond the bounds
  Dropped,      ///< tabletop: the object did not come up with the hand
  Penetrating,  ///< the hand starts deeper than max_penetration inside the object
  Unstable,     ///< the simulation diverged (MuJoCo's warnings, non-finite state)
};
const char* toString(SimOutcome outcome);

/// The six pushes, in order: +x, −x, +y, −y, +z, −z (object/world frame).
constexpr int kPushDirections = 6;
const char* pushDirectionName(int direction);  ///< "+x", …; "" for -1
Vec3 pushDirection(int direction);

struct PushResult {
  int direction = -1;
  bool held = false;
  double translation = 0.0;  ///< m, of the object at the direction's end (or when it failed)
  double rotation = 0.0;     ///< rad
  int steps = 0;
};

struct SimResult {
  SimOutcome outcome = SimOutcome::Unstable;
  bool held() const { return outcome == SimOutcome::Held; }
  std::string reason;
  int failed_direction = -1;  ///< the push that failed (force protocol), -1 if none
  double translation = 0.0;   ///< m: the object's at the end (the failed push's, else the largest)
  double rotation = 0.0;      ///< rad: likewise
  double penetration =
      0.0;  ///< m: deepest hand–object penetration at the pre-grasp posture, as DexGraspBench checks (0: none)
  int contacts = 0;                ///< hand–object contacts after the squeeze
  std::vector<int> contact_links;  ///< the hand links (tree indices) touching the object after the squeeze, sorted
  std::vector<PushResult> pushes;  ///< those run (a failure stops the rest)
  /// How the squeeze was made: Given (the grasp's own), the settings' recipe, or Closing when the grasp
  /// has no contacts for it; with its force plan's status and margin (N, 0 without forces).
  SqueezeRecipe squeeze_recipe = SqueezeRecipe::Closing;
  ForcePlanStatus force_plan = ForcePlanStatus::NotUsed;
  double force_margin = 0.0;
  long steps = 0;  ///< simulation steps taken
  /// Where the bodies ended (for pictures): the object and every hand link, world = object's start frame.
  Transform T_world_object{Transform::Identity()};
  std::vector<Transform> T_world_link;
};

class SimulationData;

/// The MuJoCo model of a hand holding an object: built from the hand's own tree and collision meshes
/// (so the simulated hand is the planned hand, whatever file it came from) and the object's convex
/// decomposition. Throws Error naming the hand file when MuJoCo refuses the model, with MuJoCo's text.
class SimulationModel {
 public:
  SimulationModel(const HandModel& hand, const ConvexDecomposition& object, const SimSettings& settings = {},
                  const std::string& object_name = "object");
  ~SimulationModel();
  SimulationModel(SimulationModel&&) noexcept;
  SimulationModel& operator=(SimulationModel&&) noexcept;

  const HandModel& hand() const;
  const SimSettings& settings() const;
  /// The MJCF the model was compiled from.
  const std::string& mjcf() const;
  /// The MJCF with one keyframe per grasp (its pre-grasp: qpos, mocap pose and servo targets), for
  /// MuJoCo's `simulate` viewer (load the file, then a key).
  std::string mjcfWithKeyframes(const std::vector<SimGrasp>& grasps) const;
  /// The compiled joints: name and range, one per simulated hand joint.
  struct JointInfo {
    std::string name;
    double lower = 0.0, upper = 0.0;
    bool actuated = false;
  };
  std::vector<JointInfo> joints() const;
  int numGeoms() const;
  int objectPieces() const;  ///< the pieces simulated
  /// Pieces MuJoCo refused (slivers whose inertia it cannot take) and left out, and their share of the
  /// pieces' volume: the deviation from the decomposition.
  int droppedPieces() const;
  double droppedVolumeFraction() const;

  struct Impl;  // opaque (MuJoCo's model and the index maps)

 private:
  friend class SimulationData;
  friend SimResult simulateGrasp(const SimulationModel&, SimulationData&, const SimGrasp&);
  friend SqueezePlan simulationSqueeze(const SimulationModel&, const SimGrasp&);
  friend std::vector<Transform> simulatedLinkPoses(const SimulationModel&, SimulationData&, const Transform&,
                                                   const Eigen::VectorXd&);
  std::unique_ptr<Impl> impl_;
};

/// One thread's workspace for a SimulationModel (MuJoCo's mjData).
class SimulationData {
 public:
  explicit SimulationData(const SimulationModel& model);
  ~SimulationData();
  SimulationData(const SimulationData&) = delete;
  SimulationData& operator=(const SimulationData&) = delete;

 private:
  friend SimResult simulateGrasp(const SimulationModel&, SimulationData&, const SimGrasp&);
  friend std::vector<Transform> simulatedLinkPoses(const SimulationModel&, SimulationData&, const Transform&,
                                                   const Eigen::VectorXd&);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The squeeze the simulation uses for a grasp: its own (Given), or the settings' recipe.
SqueezePlan simulationSqueeze(const SimulationModel& model, const SimGrasp& grasp);

/// Runs the protocol on one grasp. Bounded: at most approach + squeeze + settle + 6 × test steps
/// (tabletop: + lift + hold). Throws InvalidArgument for postures of the wrong size or non-finite values.
SimResult simulateGrasp(const SimulationModel& model, SimulationData& data, const SimGrasp& grasp);

/// Where MuJoCo puts every hand link (object frame) for a palm pose and posture, before any step: the
/// model's kinematics, to compare with the planner's (HandState). Throws as simulateGrasp for bad input.
std::vector<Transform> simulatedLinkPoses(const SimulationModel& model, SimulationData& data,
                                          const Transform& T_object_palm, const Eigen::VectorXd& posture);

/// The hand holding the object where the simulation left them, four views, to a PNG.
void saveSimulationPicture(const HandModel& hand, const Mesh& object, const SimResult& result,
                           const std::filesystem::path& path, int tile_size = 320);

}  // namespace eigengrasp
