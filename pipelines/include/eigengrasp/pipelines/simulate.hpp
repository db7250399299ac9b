#pragma once
/// \file simulate.hpp
/// `eigengrasp simulate` as a library: a grasps file's grasps tested in MuJoCo on DexGraspBench's
/// protocol (eigengrasp/simulation), the report as JSON (eigengrasp.simulation/2, docs/FORMATS.md).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/termination.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/simulation/grasp_simulation.hpp"

namespace eigengrasp {

struct SimulateOptions {
  SimSettings settings;
  DecompositionOptions decomposition;
  std::filesystem::path cache_dir;  ///< decompositions (empty: defaultDecompositionCache())
  int threads = 2;                  ///< grasps simulated in parallel
};

struct SimulateReport {
  std::string hand, object;
  std::vector<std::string> link_names;  ///< the hand's links (SimResult::contact_links index them)
  SimSettings settings;
  ConvexDecomposition decomposition;
  std::vector<SimResult> results;    ///< one per grasp, in the file's order
  std::vector<bool> simulated;       ///< per grasp: false when the stop fired before it
  std::vector<double> seconds;       ///< each grasp's simulation time, s
  std::vector<double> object_scale;  ///< per grasp, the object's scale (DexGraspBench's obj_scale); empty: 1 for all
  int held = 0;
  int run = 0;                 ///< grasps simulated (all, unless the stop fired)
  double model_seconds = 0.0;  ///< decomposition (or its cache) and MuJoCo's compile
  StopReason stopped = StopReason::None;
  std::shared_ptr<const SimulationModel> model;  ///< the compiled model (its MJCF, for the export)
};

/// A grasps file's grasps (the first `max`; 0: all) as the simulation's: palm, posture and contacts.
std::vector<SimGrasp> simGrasps(const PlannedGrasps& planned, std::size_t max = 0);

/// The model for a hand and an object mesh: the decomposition (cached) and MuJoCo's compile.
std::shared_ptr<const SimulationModel> makeSimulationModel(const HandModel& hand, const Mesh& object,
                                                           const std::string& object_name,
                                                           const SimulateOptions& options,
                                                           ConvexDecomposition* decomposition = nullptr);

/// Simulates every grasp (threads in parallel), checked against `stop` between grasps (steps: grasps done).
SimulateReport simulateGrasps(const HandModel& hand, const Mesh& object, const std::string& object_name,
                              const std::vector<SimGrasp>& grasps, const SimulateOptions& options,
                              const TerminationCondition& stop = TerminationCondition::never());

/// DexGraspBench's grasps (eigengrasp/pipelines/dexgraspbench.hpp) with their own pre-grasps, grasps
/// and squeezes, each on `object` scaled by its obj_scale (one model per scale; the report's model and
/// decomposition are those of the first grasp's scale). Throws InvalidArgument naming `where` for grasps
/// that do not fit the hand (dexGraspBenchSimGrasps).
struct DexGraspBenchGrasps;
/// The same for grasps already mapped onto the hand (dexGraspBenchSimGrasps), each with its object scale.
SimulateReport simulateAtScales(const HandModel& hand, const Mesh& object, const std::string& object_name,
                                const std::vector<SimGrasp>& grasps, const std::vector<double>& scales,
                                const SimulateOptions& options,
                                const TerminationCondition& stop = TerminationCondition::never());
SimulateReport simulateDexGraspBench(const HandModel& hand, const Mesh& object, const std::string& object_name,
                                     const DexGraspBenchGrasps& grasps, const std::string& where,
                                     const SimulateOptions& options,
                                     const TerminationCondition& stop = TerminationCondition::never());
/// The object at a scale about its frame's origin (DexGraspBench's obj_scale).
Mesh scaledMesh(const Mesh& mesh, double scale);

/// The report as eigengrasp.simulation/2 JSON.
std::string simulationJson(const SimulateReport& report);
void saveSimulation(const std::filesystem::path& path, const SimulateReport& report);

}  // namespace eigengrasp
