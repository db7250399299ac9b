// eigengrasp simulate: a grasps file tested in MuJoCo (docs/SIMULATION.md).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/pipelines/dexgraspbench.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/simulate.hpp"
#include "support.hpp"

namespace eigengrasp::cli {

int simulateCommand(const SimulateArgs& args) {
  const auto protocol = parseSimProtocol(args.protocol);
  if (!protocol)
    throw Error(ErrorCode::InvalidArgument, "--protocol", "'" + args.protocol + "' is not force or tabletop");
  if (args.grasps.empty() == args.dexgraspbench.empty())
    throw Error(ErrorCode::InvalidArgument, "simulate", "give --grasps FILE or --dexgraspbench FILE");
  const bool dgb = !args.dexgraspbench.empty();
  const std::string file = dgb ? args.dexgraspbench : args.grasps;
  if (!std::filesystem::exists(file)) throw Error(ErrorCode::FileNotFound, file, "no such grasps file");
  if (dgb && (args.hand.empty() || args.object.empty()))
    throw Error(ErrorCode::InvalidArgument, file,
                "DexGraspBench's grasps name no hand or object: give --hand and --object");
  const std::string hand_name = args.hand.empty() ? plannedGraspsHand(file) : args.hand;
  if (hand_name.empty()) throw Error(ErrorCode::InvalidArgument, file, "the file names no hand: give --hand");
  const HandModel hand = HandModel::load(resolveHandFile(hand_name));
  PlannedGrasps planned;
  DexGraspBenchGrasps bench;
  if (dgb)
    bench = loadDexGraspBench(file);
  else
    planned = loadPlannedGrasps(file, hand);  // a grasp for another hand is an error
  const std::string object_name = args.object.empty() ? planned.object : args.object;
  if (object_name.empty()) throw Error(ErrorCode::InvalidArgument, file, "the file names no object: give --object");
  const Mesh object = loadMesh(resolveObjectFile(object_name)).mesh;

  const SqueezeRecipe recipe = requireSqueezeRecipe(args.squeeze_recipe, "--squeeze-recipe");
  if (dgb && args.max > 0 && bench.grasps.size() > static_cast<std::size_t>(args.max))
    bench.grasps.resize(static_cast<std::size_t>(args.max));
  const std::vector<SimGrasp> grasps = dgb ? dexGraspBenchSimGrasps(bench, hand, file)
                                           : simGrasps(planned, static_cast<std::size_t>(std::max(0, args.max)));

  SimulateOptions options;
  options.settings.protocol = *protocol;
  options.settings.squeeze = args.squeeze;
  options.settings.squeeze_recipe = recipe;
  options.settings.squeeze_depth = args.squeeze_depth;
  options.settings.friction = args.friction;
  if (args.full_pushes) options.settings.rest_checks = 0;
  options.threads = args.threads;
  std::fprintf(stderr, "simulate: %zu grasps of %s on %s, %s protocol\n", grasps.size(), hand.name().c_str(),
               object_name.c_str(), toString(*protocol));
  std::vector<double> scales;
  for (const auto& g : bench.grasps) scales.push_back(g.obj_scale);
  const SimulateReport report = dgb ? simulateAtScales(hand, object, object_name, grasps, scales, options)
                                    : simulateGrasps(hand, object, object_name, grasps, options);
  for (std::size_t i = 0; i < report.results.size(); ++i) {
    const SimResult& r = report.results[i];
    std::printf("grasp %zu: %-11s %s (%.1f mm, %.1f°; %d contacts; %.0f ms)\n", i, toString(r.outcome),
                r.reason.c_str(), 1e3 * r.translation, r.rotation * 180.0 / M_PI, r.contacts, 1e3 * report.seconds[i]);
  }
  std::printf(
      "%d of %zu held (%s protocol); object: %zu convex pieces, within %.1f mm of its mesh (one hull: %.1f mm); model "
      "%.0f ms\n",
      report.held, report.results.size(), toString(*protocol), report.decomposition.pieces.size(),
      1e3 * report.decomposition.deviation.max, 1e3 * report.decomposition.deviation.single_hull_max,
      1e3 * report.model_seconds);
  saveSimulation(args.out, report);
  std::printf("wrote %s\n", args.out.c_str());
  if (!args.export_mjcf.empty()) {
    std::vector<SimGrasp> keyed;  // the model is the first grasp's scale: the grasps at that scale
    for (std::size_t i = 0; i < grasps.size(); ++i)
      if (report.object_scale.empty() || report.object_scale[i] == report.object_scale[0]) keyed.push_back(grasps[i]);
    io::writeFile(args.export_mjcf, report.model->mjcfWithKeyframes(keyed));
    std::printf("wrote %s (MuJoCo MJCF, a keyframe per grasp: mujoco-simulate %s)\n", args.export_mjcf.c_str(),
                args.export_mjcf.c_str());
  }
  if (!args.render.empty() && !report.results.empty()) {
    std::size_t pick = 0;
    for (std::size_t i = 0; i < report.results.size(); ++i)
      if (report.results[i].held()) {
        pick = i;
        break;
      }
    saveSimulationPicture(hand, report.object_scale.empty() ? object : scaledMesh(object, report.object_scale[pick]),
                          report.results[pick], args.render);
    std::printf("wrote %s (grasp %zu, %s)\n", args.render.c_str(), pick, toString(report.results[pick].outcome));
  }
  return report.held > 0 ? 0 : 1;
}

}  // namespace eigengrasp::cli
