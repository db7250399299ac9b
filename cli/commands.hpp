#pragma once
// The eigengrasp CLI's jobs, one function per subcommand; cli_main.cpp only parses arguments.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/simulation/grasp_simulation.hpp"

namespace eigengrasp::cli {

struct HandInfoArgs {
  std::string hand;
  bool json = false;
};

struct HandRenderArgs {
  std::string hand;
  std::vector<double> amplitudes;  ///< empty: the eigengrasp origin
  std::string out = "hand.png";
  int size = 400;
};

struct HandNewArgs {
  std::string from, out, name, palm, json;
  std::vector<double> approach;
  std::vector<std::string> check{"mug", "soup_can"};
  long check_steps = 40000;
};

struct PcaArgs {
  std::string csv;
  int components = 2;
  std::string out = "eigen.yaml";
};

struct AutoGraspArgs {
  std::string hand = "human20";
  std::string object = "mug";
  std::vector<double> amplitudes;         ///< pre-grasp posture (empty: the eigengrasp origin)
  bool open = false;                      ///< start from the fully open posture instead
  std::vector<double> approach{1, 0, 0};  ///< world direction the hand moves along to reach the object
  double roll = 0.0;                      ///< rotation about the approach direction, rad
  double standoff = 0.01;                 ///< gap between approach point and object surface, m
  std::string out = "grasp.png";          ///< "none": no picture
  std::string json;                       ///< also write the result here ("-" for stdout)
  int size = 400;
};

struct MeshInfoArgs {
  std::string file;
  double scale = 1.0;
};

struct PlanArgs {
  std::string hand = "human20";
  std::string object = "mug";
  std::vector<std::string> targets;  ///< name=value:confidence
  std::string target_posture;        ///< YAML {joint: rad}, projected onto the eigengrasps
  double confidence = 0.8;
  std::string budget = "1s";
  int max_grasps = 10;
  long max_steps = 0;  ///< stop after this many annealing steps (0: none): reproducible on any thread count
  int chains = 4;      ///< annealing chains (PlannerOptions::chains)
  std::uint64_t seed = 1;
  int threads = 2;
  std::string energy = "guided";
  std::string params = "online";
  std::vector<std::string> param;          ///< NAME=VALUE overrides of the annealing parameters
  bool for_physics = false;                ///< plan for physics (plan_for.hpp); the three below override it
  std::optional<double> closure_friction;  ///< PlannerOptions::closure_friction
  std::optional<double> min_epsilon;       ///< PlannerOptions::min_epsilon
  std::optional<double> min_margin;        ///< PlannerOptions::min_margin, N
  std::string plan_on;                     ///< mesh | hulls (the simulation's shape, simulatedShape)
  std::string validate;  ///< force | tabletop: keep only grasps that hold in MuJoCo (heldInSimulation)
  std::string out = "grasps.json";
  std::string moveit;         ///< also write the grasps as moveit_msgs/Grasp JSON (object frame)
  std::string dexgraspbench;  ///< also write them in DexGraspBench's layout (pre-grasp, grasp, squeeze)
  std::string render;
};

struct OnlineArgs {
  std::string hand = "human20";
  std::string object = "mug";
  int udp = 0;                 ///< listen on 127.0.0.1:udp instead of stdin
  std::string replay;          ///< play a recorded trace instead of stdin
  std::string budget = "10s";  ///< per intent
  int max_grasps = 5;          ///< per intent
  int threads = 2;
  std::uint64_t seed = 1;
  std::string energy = "guided";
  std::string params = "online";
  double duration = 0.0;  ///< s; 0: until the source ends or a signal
};

struct ExperimentArgs {
  std::string kind;  ///< monkey | human
  std::string out = "experiment";
  int trials = 5;           ///< monkey: generated inputs per object (each planned at every σ)
  double confidence = 0.5;  ///< human: σ of every target
  std::string budget;       ///< per trial; empty: 2 s (monkey), 10 s (human)
  std::uint64_t seed = 1;
  int threads = 2;
  std::string op = "glove";  ///< the operator's noise: glove (CyberGlove + Flock of Birds) or cortical
  long max_steps = 0;        ///< per trial, besides the budget (0: none): the same trials on any thread count
};

struct LocalizeArgs {
  std::string image, camera, registry;  ///< the image form
  double tag_size = 0.0;                ///< m; tags alone, without a registry
  std::string family = "tag36h11";
  double decimate = 2.0;
  int threads = 1;
  bool no_refine = false;
  std::string pose = "ippe";  ///< ippe | apriltag
  std::string cloud;          ///< the point-cloud form
  std::string models;         ///< folder of known models (PCD or meshes) to register
  bool unknown_as_hull = false;
  bool upright_only = false;        ///< cloud: models standing as scanned only, not lying on their other faces
  double voxel = 0.005;             ///< m, the segmentation's downsampling
  double cluster_tolerance = 0.02;  ///< m
  bool euclidean = false;           ///< plain Euclidean clusters: no split at concave creases, no overhang joins
  std::string out;                  ///< JSON
  std::string annotate;             ///< PNG
  std::vector<double> camera_pose;  ///< T_world_camera: x, y, z (m), qw, qx, qy, qz; empty: camera frame only
};

struct ReachArgs {
  std::string scene;   ///< reach scene YAML (docs/FORMATS.md)
  std::string grasps;  ///< grasps JSON from `eigengrasp plan --out`
  std::string out = "trajectory.json";
  std::string render;  ///< PNG: the arm at pre-grasp and at grasp
  std::string planner = "RRTConnect";
  double plan_time = 1.0;    ///< s per OMPL solve
  double standoff = 0.10;    ///< m
  double resolution = 0.02;  ///< rad
  double budget = 30.0;      ///< s for all the grasps tried
  int count = 1;             ///< reachable grasps to keep
  bool no_timing = false;
  std::uint64_t seed = 1;
  int size = 480;
};

struct RunArgs {
  std::string scene;        ///< run scene YAML (docs/FORMATS.md)
  std::string out = "run";  ///< folder: result.json, reach.png, scene.gltf
  bool no_render = false;
  int size = 480;
  long seed = -1;  ///< ≥ 0: the planner's seed instead of the scene's plan.seed
};

struct EvalArgs {
  std::string dataset;  ///< dataset YAML (docs/FORMATS.md)
  std::string out = "eval";
  std::string shard;  ///< "i/n": this run takes every n-th trial from the i-th (0-based)
  int workers = 2;    ///< trials in parallel, one planner chain each
  bool no_report = false;
  bool merge = false;                   ///< join the shards' trials.csv in `inputs` into `out`
  std::string simulate;                 ///< force | tabletop: test each trial's grasp in MuJoCo (overrides the dataset)
  bool validate_in_simulation = false;  ///< keep only grasps that hold while planning
  std::string plan_for;                 ///< physics | geometry: overrides the dataset's plan_for
  std::string plan_on;                  ///< mesh | hulls: overrides the dataset's plan_on
  double closure_friction = -1.0;       ///< ≥ 0: overrides the dataset's closure_friction
  double min_epsilon = -1.0;            ///< ≥ 0: overrides the dataset's min_epsilon
  double min_margin = -1.0;             ///< ≥ 0: overrides the dataset's min_margin
  std::vector<std::string> inputs;
};

int handInfo(const HandInfoArgs& args);
struct SimulateArgs {
  std::string hand;           ///< empty: the grasps file's
  std::string object;         ///< empty: the grasps file's
  std::string grasps;         ///< eigengrasp.grasps/1 file (eigengrasp plan --out)
  std::string dexgraspbench;  ///< or DexGraspBench's layout (JSON), with --hand and --object
  std::string protocol = "force";
  std::string out = "sim.json";
  std::string render;       ///< PNG of the first held grasp (else the first) after the test
  std::string export_mjcf;  ///< the model with a keyframe per grasp
  int max = 0;              ///< simulate only the first N grasps (0: all)
  int threads = 2;
  double squeeze = SimSettings{}.squeeze;                               ///< rad at the joint that moves most
  std::string squeeze_recipe = toString(SimSettings{}.squeeze_recipe);  ///< SqueezeRecipe's names
  double squeeze_depth = SimSettings{}.squeeze_depth;                   ///< m, with normals
  double friction = SimSettings{}.friction;
  bool full_pushes = false;  ///< no early stop at rest: every push its full 2 s
};
int simulateCommand(const SimulateArgs& args);

int localizeCommand(const LocalizeArgs& args);
int localizeCloudCommand(const LocalizeArgs& args);
int reachCommand(const ReachArgs& args);
int runCommand(const RunArgs& args);
int evalCommand(const EvalArgs& args);
int experimentCommand(const ExperimentArgs& args);
int onlineCommand(const OnlineArgs& args);
int planCommand(const PlanArgs& args);
int handRender(const HandRenderArgs& args);
/// Exit 0 when the drafted hand plans on every check object, 1 when it loads but does not (its files are
/// written all the same), 2 for bad input.
int handNew(const HandNewArgs& args);
int pca(const PcaArgs& args);
int autoGraspCommand(const AutoGraspArgs& args);
int meshInfo(const MeshInfoArgs& args);

}  // namespace eigengrasp::cli
