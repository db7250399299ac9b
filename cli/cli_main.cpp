// eigengrasp: the command-line tool. One subcommand per job; errors are one line on stderr, exit code 2.
#include <CLI/CLI.hpp>
#include <iostream>
#include <limits>

#include "commands.hpp"
#include "eigengrasp/core/error.hpp"

int main(int argc, char** argv) {
  using namespace eigengrasp::cli;
  CLI::App app{"eigengrasp: dexterous grasp planning in eigengrasp space (units: metres, radians)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "eigengrasp 0.1.0");

  auto* hand = app.add_subcommand("hand", "Inspect and render hand models");
  hand->require_subcommand(1);
  HandInfoArgs info;
  auto* info_cmd = hand->add_subcommand("info", "Print a hand's DOFs, eigengrasps and virtual contacts");
  info_cmd->add_option("hand", info.hand, "hand name (datasets/hands/<name>) or path to a hand.yaml")->required();
  info_cmd->add_flag("--json", info.json, "print JSON instead of text");

  HandRenderArgs render;
  auto* render_cmd = hand->add_subcommand("render", "Render a hand posture to a PNG (four views)");
  render_cmd->add_option("hand", render.hand, "hand name or path to a hand.yaml")->required();
  render_cmd->add_option("--amplitudes,-a", render.amplitudes, "eigengrasp amplitudes a1,a2,... (default: origin)")
      ->delimiter(',');
  render_cmd->add_option("--out,-o", render.out, "output PNG")->capture_default_str();
  render_cmd->add_option("--size", render.size, "tile size in pixels")
      ->capture_default_str()
      ->check(CLI::Range(16, 4096));
  HandNewArgs hand_new;
  auto* new_cmd =
      hand->add_subcommand("new",
                           "Draft a working hand.yaml from a URDF or MJCF: palm, approach, closing, eigengrasps, "
                           "virtual contacts guessed (docs/ADD_A_HAND.md); a render and a planning check");
  new_cmd->add_option("--from", hand_new.from, "the robot description: model.urdf or model.xml (MJCF)")->required();
  new_cmd->add_option("--out,-o", hand_new.out, "folder to write hand.yaml and hand.png into")->required();
  new_cmd->add_option("--name", hand_new.name, "the hand's name (default: the description's file name)");
  new_cmd->add_option("--palm", hand_new.palm, "the palm link (default: the deepest link every fingertip hangs from)");
  new_cmd
      ->add_option("--approach", hand_new.approach,
                   "approach direction x,y,z in the palm frame (default: the side the fingers curl to)")
      ->delimiter(',')
      ->expected(3);
  new_cmd->add_option("--check", hand_new.check, "objects to plan on as a check (names or meshes; 'none': no check)")
      ->capture_default_str()
      ->delimiter(',');
  new_cmd->add_option("--check-steps", hand_new.check_steps, "annealing steps per check object")
      ->capture_default_str()
      ->check(CLI::Range(100L, 10000000L));
  new_cmd->add_option("--json", hand_new.json, "write the report as JSON to this file ('-': stdout)");

  PcaArgs pca_args;
  auto* pca_cmd =
      app.add_subcommand("pca", "Fit eigengrasps to recorded postures (CSV: header of joint names, rows in rad)");
  pca_cmd->add_option("postures", pca_args.csv, "posture CSV")->required();
  pca_cmd->add_option("--components,-k", pca_args.components, "number of eigengrasps")->capture_default_str();
  pca_cmd->add_option("--out,-o", pca_args.out, "output eigengrasp YAML")->capture_default_str();

  AutoGraspArgs ag;
  auto* ag_cmd =
      app.add_subcommand("autograsp", "Place a hand before an object, close it to contact, report contacts and render");
  ag_cmd->add_option("--hand", ag.hand, "hand name or hand.yaml")->capture_default_str();
  ag_cmd->add_option("--object", ag.object, "object name (datasets/objects/<name>) or mesh file (metres)")
      ->capture_default_str();
  ag_cmd->add_option("--amplitudes,-a", ag.amplitudes, "pre-grasp eigengrasp amplitudes (default: origin)")
      ->delimiter(',');
  ag_cmd->add_flag("--open", ag.open, "start from the fully open hand (overrides --amplitudes)");
  ag_cmd->add_option("--approach", ag.approach, "approach direction in the object frame x,y,z")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  ag_cmd->add_option("--roll", ag.roll, "roll about the approach direction, rad")->capture_default_str();
  ag_cmd->add_option("--standoff", ag.standoff, "gap between the hand's approach point and the object, m")
      ->capture_default_str();
  ag_cmd->add_option("--out,-o", ag.out, "output PNG ('none': no picture)")->capture_default_str();
  ag_cmd->add_option("--json", ag.json, "write the result as JSON to this file ('-' for stdout)");
  ag_cmd->add_option("--size", ag.size, "tile size in pixels")->capture_default_str()->check(CLI::Range(16, 4096));

  PlanArgs plan;
  auto* plan_cmd = app.add_subcommand(
      "plan", "Plan form-closure grasps by simulated annealing in eigengrasp space, steered by targets");
  plan_cmd->add_option("--hand", plan.hand, "hand name or hand.yaml")->capture_default_str();
  plan_cmd->add_option("--object", plan.object, "object name or closed mesh file (metres)")->capture_default_str();
  plan_cmd->add_option("--target", plan.targets,
                       "operator target NAME=VALUE:CONFIDENCE, e.g. a1=0.4:0.9 or roll=1.2:0.5 (repeatable)");
  plan_cmd->add_option("--target-posture", plan.target_posture,
                       "YAML {joint: rad} posture projected onto the eigengrasps as targets");
  plan_cmd->add_option("--confidence", plan.confidence, "σ for --target-posture, in [0, 1]")->capture_default_str();
  plan_cmd->add_option("--budget", plan.budget, "time budget: 1s, 250ms, 2.5")->capture_default_str();
  plan_cmd->add_option("--max-grasps", plan.max_grasps, "stop after this many distinct grasps")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  plan_cmd
      ->add_option("--max-steps", plan.max_steps,
                   "stop after this many annealing steps (0: none); unless the budget cuts in first, the same grasps "
                   "on any machine and thread count")
      ->capture_default_str();
  plan_cmd
      ->add_option(
          "--seed", plan.seed,
          "random seed: with a step or grasp-count stop, the same seed gives the same grasps on any thread count")
      ->capture_default_str();
  plan_cmd->add_option("--chains", plan.chains, "annealing chains (the results depend on this, not on --threads)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  plan_cmd->add_option("--threads", plan.threads, "threads that run the chains")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  plan_cmd->add_option("--energy", plan.energy, "search energy: guided, contact, potential_quality")
      ->capture_default_str();
  plan_cmd->add_option("--params", plan.params, "GraspIt! annealing set: online, default, loop, strict, modified")
      ->capture_default_str();
  plan_cmd->add_option("--param", plan.param,
                       "override an annealing parameter NAME=VALUE (YC, HC, YDIMS, HDIMS, NBR_ADJ, ERR_ADJ, T0, K0)");
  plan_cmd->add_flag("--for-physics", plan.for_physics,
                     "plan grasps that hold in the simulation: μ 0.6 (the simulation's), on the convex decomposition "
                     "it tests, ε ≥ 0.05 "
                     "(parallel jaws: ε ≥ 0.02); the flags below override each part");
  plan_cmd
      ->add_option("--closure-friction", plan.closure_friction,
                   "μ every contact must close with (default 0: the hand file's materials; 0.6: the simulation's, "
                   "docs/SIMULATION.md)")
      ->check(CLI::Range(0.0, 10.0));
  plan_cmd->add_option("--min-epsilon", plan.min_epsilon, "keep only grasps whose ε is at least this (default 0)")
      ->check(CLI::Range(0.0, 0.99));
  plan_cmd
      ->add_option(
          "--min-margin", plan.min_margin,
          "keep only grasps whose squeeze resists a push of at least this many N (default 0; the test pushes 1 N)")
      ->check(CLI::Range(0.0, 1000.0));
  plan_cmd->add_option("--validate", plan.validate,
                       "force or tabletop: keep only grasps that hold in MuJoCo on that protocol (a grasp that drops "
                       "is tried with gentler "
                       "squeezes; docs/SIMULATION.md)");
  plan_cmd->add_option("--plan-on", plan.plan_on,
                       "mesh (the default), or hulls: the object's convex decomposition, the shape `simulate` tests");
  plan_cmd->add_option("--out,-o", plan.out, "grasps JSON")->capture_default_str();
  plan_cmd->add_option("--render", plan.render, "PNG of the best grasp");
  plan_cmd->add_option("--moveit", plan.moveit,
                       "also write the grasps as moveit_msgs/Grasp JSON (object frame; docs/FORMATS.md)");
  plan_cmd->add_option("--dexgraspbench", plan.dexgraspbench,
                       "also write the grasps in DexGraspBench's layout: joint_names, and per grasp pregrasp_qpos, "
                       "grasp_qpos, squeeze_qpos (docs/FORMATS.md)");

  OnlineArgs online;
  auto* online_cmd = app.add_subcommand("online",
                                        "Shared control: plan on-line from a stream of operator intents (JSON lines, "
                                        "docs/ONLINE.md); grasps out as JSON lines");
  online_cmd->add_option("--hand", online.hand, "hand name or hand.yaml")->capture_default_str();
  online_cmd->add_option("--object", online.object, "object name or closed mesh file (metres)")->capture_default_str();
  online_cmd->add_option("--udp", online.udp, "read datagrams on 127.0.0.1:PORT instead of stdin (BCI2000 WATCH style)")
      ->check(CLI::Range(1, 65535));
  online_cmd->add_option("--replay", online.replay,
                         "play a recorded trace (JSON lines) at its own timestamps instead of stdin");
  online_cmd->add_option("--budget", online.budget, "give up on an intent with no grasp after this: 10s, 500ms")
      ->capture_default_str();
  online_cmd->add_option("--max-grasps", online.max_grasps, "grasps per intent, then the chains idle until the next")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  online_cmd->add_option("--threads", online.threads, "annealing chains in parallel")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  online_cmd->add_option("--seed", online.seed, "random seed")->capture_default_str();
  online_cmd->add_option("--energy", online.energy, "search energy: guided, contact, potential_quality")
      ->capture_default_str();
  online_cmd->add_option("--params", online.params, "GraspIt! annealing set: online, default, loop, strict, modified")
      ->capture_default_str();
  online_cmd
      ->add_option("--duration", online.duration, "stop after this many seconds (0: when the input ends, or on Ctrl-C)")
      ->capture_default_str();
  ExperimentArgs exp;
  auto* exp_cmd = app.add_subcommand("experiment",
                                     "The paper's experiments with generated operators: 'monkey' (Fig. 3, >= 500 "
                                     "trials) or 'human' (64 targets); CSV, plots, renders, index.html");
  exp_cmd->add_option("kind", exp.kind, "monkey or human")->required()->check(CLI::IsMember({"monkey", "human"}));
  exp_cmd->add_option("--out,-o", exp.out, "output folder")->capture_default_str();
  exp_cmd
      ->add_option("--trials", exp.trials, "monkey: generated inputs per object, each planned at 12 confidence levels")
      ->capture_default_str();
  exp_cmd->add_option("--confidence", exp.confidence, "human: σ of every target, in [0, 1]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  exp_cmd->add_option("--budget", exp.budget, "time budget per trial (default 2s monkey, 10s human)");
  exp_cmd->add_option("--seed", exp.seed, "random seed (recorded grasps, noise, trials)")->capture_default_str();
  exp_cmd->add_option("--threads", exp.threads, "annealing chains per trial")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  exp_cmd
      ->add_option("--max-steps", exp.max_steps,
                   "annealing steps per trial besides the budget (0: none); with it, the same trials on any --threads")
      ->capture_default_str();
  exp_cmd
      ->add_option("--operator", exp.op,
                   "the operator's noise: glove (CyberGlove 5° per joint, Flock of Birds 1.8 mm / 0.5°) or cortical "
                   "(15°, 20 mm, 10°)")
      ->capture_default_str();
  LocalizeArgs loc;
  auto* loc_cmd = app.add_subcommand("localize",
                                     "Find objects: AprilTags in an image (--image --camera [--registry | --tag-size]) "
                                     "or a tabletop point cloud (--cloud); JSON and an annotated picture");
  loc_cmd->add_option("--image", loc.image, "image with AprilTags (PNG, JPEG, ...)");
  loc_cmd->add_option("--camera", loc.camera, "OpenCV calibration YAML/XML (camera_matrix, distortion_coefficients)");
  loc_cmd->add_option("--registry", loc.registry,
                      "tag registry YAML: which tags are on which objects (docs/FORMATS.md)");
  loc_cmd->add_option("--tag-size", loc.tag_size,
                      "without a registry: the black square's edge, m; each tag is reported alone");
  loc_cmd->add_option("--family", loc.family, "tag family (without a registry)")->capture_default_str();
  loc_cmd->add_option("--decimate", loc.decimate, "quad decimation (1: full resolution)")->capture_default_str();
  loc_cmd->add_option("--threads", loc.threads, "detector threads")->capture_default_str()->check(CLI::Range(1, 64));
  loc_cmd->add_flag("--no-refine", loc.no_refine, "do not refine quad edges");
  loc_cmd->add_option("--pose", loc.pose, "tag pose method: ippe (cv::solvePnP IPPE_SQUARE) or apriltag")
      ->capture_default_str();
  loc_cmd->add_option("--cloud", loc.cloud, "point cloud (PCD or PLY) of a tabletop scene");
  loc_cmd->add_option("--models", loc.models, "folder of known object models to register (PCD clouds or meshes)");
  loc_cmd->add_flag("--unknown-as-hull", loc.unknown_as_hull,
                    "report unmatched clusters as objects with a convex-hull mesh");
  loc_cmd->add_flag("--upright-only", loc.upright_only,
                    "cloud: try the models standing as scanned only, not lying on their other faces (faster where "
                    "objects stand upright)");
  loc_cmd->add_option("--voxel", loc.voxel, "cloud: downsampling voxel, m")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  loc_cmd->add_option("--cluster-tolerance", loc.cluster_tolerance, "cloud: points this close join one object, m")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  loc_cmd->add_flag("--euclidean", loc.euclidean,
                    "cloud: plain Euclidean clusters (do not split touching objects at concave creases)");
  loc_cmd->add_option("--out,-o", loc.out, "write the result as JSON");
  loc_cmd->add_option("--annotate", loc.annotate, "write a picture: tag outlines and axes, or the clusters coloured");
  loc_cmd
      ->add_option("--camera-pose", loc.camera_pose,
                   "the camera in the world x,y,z,qw,qx,qy,qz (m): objects also get T_world_object")
      ->delimiter(',');
  ReachArgs reach;
  auto* reach_cmd = app.add_subcommand(
      "reach",
      "Plan the arm's reach to planned grasps: IK, OMPL to a pre-grasp, a straight approach, closing; JSON trajectory");
  reach_cmd->add_option("--scene", reach.scene, "reach scene YAML: arm, hand, table, objects, target (docs/FORMATS.md)")
      ->required();
  reach_cmd->add_option("--grasps", reach.grasps, "grasps JSON from `eigengrasp plan --out` (object frame), best first")
      ->required();
  reach_cmd->add_option("--out,-o", reach.out, "trajectory JSON")->capture_default_str();
  reach_cmd->add_option("--render", reach.render, "PNG of the arm at the pre-grasp and at the grasp");
  reach_cmd
      ->add_option("--planner", reach.planner,
                   "OMPL planner: RRTConnect, RRT, RRTstar, PRM, KPIECE1, BKPIECE1, LBKPIECE1, EST, BiEST, SBL, …")
      ->capture_default_str();
  reach_cmd->add_option("--plan-time", reach.plan_time, "seconds per OMPL solve")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  reach_cmd->add_option("--standoff", reach.standoff, "pre-grasp distance back along the approach, m")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  reach_cmd->add_option("--resolution", reach.resolution, "collision-checking step in joint space, rad")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  reach_cmd->add_option("--budget", reach.budget, "seconds for every grasp tried together; the rest are left untried")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  reach_cmd->add_option("--count", reach.count, "reachable grasps to find (in quality order)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  reach_cmd->add_flag("--no-timing", reach.no_timing, "waypoints without times");
  reach_cmd->add_option("--seed", reach.seed, "random seed (IK restarts, OMPL)")->capture_default_str();
  reach_cmd->add_option("--size", reach.size, "render tile size, px")
      ->capture_default_str()
      ->check(CLI::Range(64, 4096));
  RunArgs run;
  auto* run_cmd =
      app.add_subcommand("run",
                         "One scene end to end: localize the objects (tags or a point cloud), pick the target, plan "
                         "grasps, rank them by reachability, plan the reach; result.json, trajectory.json (arm and "
                         "hand JointTrajectory groups), grasp.moveit.json, reach.png, scene.gltf (Y-up, animated)");
  run_cmd
      ->add_option("--scene", run.scene,
                   "run scene YAML: camera, image and tag registry, arm, hand, table, target, intent (docs/FORMATS.md)")
      ->required();
  run_cmd->add_option("--out,-o", run.out, "output folder")->capture_default_str();
  run_cmd->add_flag("--no-render", run.no_render, "no PNG (the glTF scene is still written)");
  run_cmd->add_option("--size", run.size, "render tile size, px")->capture_default_str()->check(CLI::Range(64, 4096));
  run_cmd->add_option("--seed", run.seed, "the planner's seed, instead of the scene's plan.seed")
      ->check(CLI::Range(0L, std::numeric_limits<long>::max()));
  EvalArgs ev;
  auto* eval_cmd = app.add_subcommand("eval",
                                      "The planner over a dataset (objects × hands × σ × seeds): trials.csv "
                                      "(resumable, shardable), an HTML report with plots");
  eval_cmd->add_option("--dataset", ev.dataset, "dataset YAML (docs/FORMATS.md)");
  eval_cmd->add_option("--out,-o", ev.out, "output folder (a rerun resumes: finished trials are skipped)")
      ->capture_default_str();
  eval_cmd->add_option("--shard", ev.shard,
                       "i/n: run the i-th of n deterministic slices (0-based); join them with `eval merge`");
  eval_cmd->add_option("--workers", ev.workers, "trials in parallel")->capture_default_str()->check(CLI::Range(1, 64));
  eval_cmd->add_flag("--no-report", ev.no_report, "trials only");
  eval_cmd->add_option(
      "--simulate", ev.simulate,
      "test each trial's grasp in MuJoCo: force or tabletop (the sim_held column; docs/SIMULATION.md)");
  eval_cmd->add_flag("--validate-in-simulation", ev.validate_in_simulation,
                     "keep only grasps that hold in simulation while planning (implies --simulate force)");
  eval_cmd->add_option("--plan-for", ev.plan_for,
                       "physics or geometry (overrides the dataset's plan_for; physics by default: plan_for.hpp)");
  eval_cmd
      ->add_option("--closure-friction", ev.closure_friction,
                   "μ every contact must close with (overrides the dataset's closure_friction; 0.6: the simulation's)")
      ->check(CLI::Range(0.0, 10.0));
  eval_cmd->add_option("--plan-on", ev.plan_on, "mesh or hulls (overrides the dataset's plan_on)");
  eval_cmd
      ->add_option("--min-epsilon", ev.min_epsilon,
                   "keep only grasps whose ε is at least this (overrides the dataset's min_epsilon)")
      ->check(CLI::Range(0.0, 0.99));
  eval_cmd
      ->add_option("--min-margin", ev.min_margin,
                   "keep only grasps whose squeeze resists at least this push, N (overrides the dataset's min_margin)")
      ->check(CLI::Range(0.0, 1000.0));
  auto* merge_cmd =
      eval_cmd->add_subcommand("merge", "Join shards: eigengrasp eval merge --out DIR [--dataset D] SHARD_DIR...");
  merge_cmd->add_option("inputs", ev.inputs, "the shards' output folders")->required();
  merge_cmd->add_option("--out,-o", ev.out, "output folder")->capture_default_str();
  merge_cmd->add_option("--dataset", ev.dataset, "the dataset (for the renders of the best grasps)");
  SimulateArgs sim;
  auto* sim_cmd = app.add_subcommand(
      "simulate",
      "Test grasps in physics (MuJoCo, DexGraspBench's protocol: docs/SIMULATION.md): held or not, and why");
  auto* sim_grasps = sim_cmd->add_option("--grasps,-g", sim.grasps, "grasps JSON (eigengrasp plan --out)");
  auto* sim_dgb = sim_cmd->add_option(
      "--dexgraspbench", sim.dexgraspbench,
      "or grasps in DexGraspBench's layout (JSON: joint_names, and per grasp pregrasp_qpos, grasp_qpos, squeeze_qpos, "
      "obj_scale, obj_pose; docs/FORMATS.md), each tested with its own three postures; needs --hand and --object");
  sim_grasps->excludes(sim_dgb);
  sim_dgb->excludes(sim_grasps);
  sim_cmd->add_option("--hand", sim.hand,
                      "hand name or hand.yaml (default: the grasps file's; another hand is an error)");
  sim_cmd->add_option("--object", sim.object, "object name or mesh file (default: the grasps file's)");
  sim_cmd->add_option("--protocol", sim.protocol, "force: six 1 N pushes, no gravity; tabletop: gravity, lift 10 cm")
      ->capture_default_str();
  sim_cmd->add_option("--out,-o", sim.out, "report JSON (eigengrasp.simulation/2)")->capture_default_str();
  sim_cmd->add_option("--render", sim.render, "PNG: the first held grasp (else the first) after the test");
  sim_cmd->add_option("--export-mjcf", sim.export_mjcf,
                      "write the MuJoCo model, one keyframe per grasp (opens in MuJoCo's simulate)");
  sim_cmd->add_option("--max", sim.max, "only the first N grasps (0: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  sim_cmd->add_option("--threads", sim.threads, "grasps simulated in parallel")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  sim_cmd
      ->add_option("--squeeze", sim.squeeze,
                   "how far the squeeze presses past the grasp, rad at the joint that moves most")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 2.0));
  sim_cmd
      ->add_option("--squeeze-recipe,--squeeze-along", sim.squeeze_recipe,
                   "the squeeze of a grasp that gives none: forces (contact forces resisting the six pushes, dq = K^-1 "
                   "J^T f); balanced (the contacts' balanced internal forces, --squeeze rad at most); closing (along "
                   "the hand's closing direction); normals (each contact --squeeze-depth into the object); bodex (2 "
                   "q_grasp - q_pregrasp); scaled (1.1 q). A grasp's own squeeze is always used (docs/SIMULATION.md)")
      ->capture_default_str();
  sim_cmd->add_option("--squeeze-depth", sim.squeeze_depth, "with --squeeze-along normals, m")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  sim_cmd->add_option("--friction", sim.friction, "sliding friction of every contact")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 5.0));
  sim_cmd->add_flag("--full-pushes", sim.full_pushes,
                    "run every push its full 2 s (no stop once the object is at rest)");

  MeshInfoArgs mesh;
  auto* mesh_cmd = app.add_subcommand("mesh", "Load a mesh and print what was found (triangles, closed, volume)");
  mesh_cmd->add_option("file", mesh.file, "OBJ, STL, PLY, ... file")->required();
  mesh_cmd->add_option("--scale", mesh.scale, "scale factor to metres (e.g. 0.001 for mm)")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "eigengrasp: error: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    if (*info_cmd) return handInfo(info);
    if (*render_cmd) return handRender(render);
    if (*new_cmd) return handNew(hand_new);
    if (*pca_cmd) return pca(pca_args);
    if (*ag_cmd) return autoGraspCommand(ag);
    if (*mesh_cmd) return meshInfo(mesh);
    if (*plan_cmd) return planCommand(plan);
    if (*online_cmd) return onlineCommand(online);
    if (*exp_cmd) return experimentCommand(exp);
    if (*loc_cmd) return localizeCommand(loc);
    if (*reach_cmd) return reachCommand(reach);
    if (*run_cmd) return runCommand(run);
    if (*sim_cmd) return simulateCommand(sim);
    if (*eval_cmd) {
      ev.merge = static_cast<bool>(*merge_cmd);
      if (!ev.merge && ev.dataset.empty())
        throw eigengrasp::Error(eigengrasp::ErrorCode::InvalidArgument, "eval", "--dataset is required");
      return evalCommand(ev);
    }
  } catch (const std::exception& e) {
    std::cerr << "eigengrasp: error: " << e.what() << "\n";
    return 2;
  }
  return 2;
}
