#pragma once
/// \file validate.hpp
/// Physics in the planner: a PlannerOptions::accept filter that keeps only grasps that hold in
/// simulation (validate while planning), and the planner's grasp as a simulation's grasp.
#include <functional>
#include <memory>

#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/simulation/grasp_simulation.hpp"

namespace eigengrasp {

/// The planner's grasp for simulateGrasp: its palm, its closed posture and contacts, and its physics
/// (PlannedGrasp::squeeze: the closing's start and the squeeze; the planner's `pre_grasp` is where its
/// search stood, often wide open, and is not used).
SimGrasp simGrasp(const PlannedGrasp& grasp);
/// The same from a grasp's parts (a grasps file's): palm, closed posture and the planner's contacts.
SimGrasp simGrasp(const Transform& T_object_palm, const Eigen::VectorXd& posture,
                  const std::vector<GraspContact>& contacts);

/// A grasp's physics made gentler (or firmer, press > 1): its closing started `start` of the way from the grasp to its
/// own start, and its squeeze pressing `press` of the way from the grasp to its targets (torques and forces scaled with
/// it). The fingers then meet the free object closer together in time, and a squeeze that overpowers it presses less.
/// The squeeze stays within the hand's joint limits (`clamped` set when they cut it).
SqueezePlan gentlerSqueeze(const HandModel& hand, const SqueezePlan& plan, const Eigen::VectorXd& grasp, double start,
                           double press);

/// The physics-in-the-loop search: after the grasp as planned, these (start, press) of gentlerSqueeze,
/// in order, until one holds: the closing started a fifth of the way, pressing as planned, half as far,
/// and half again as far. Measured in docs/PERFORMANCE.md ("Planning for physics").
struct PhysicsSearch {
  std::vector<std::pair<double, double>> variants{{0.2, 1.0}, {0.2, 0.5}, {0.2, 1.5}};
};

/// A filter for PlannerOptions::accept: simulates each form-closure grasp (on the finding thread, with
/// a workspace of its own from a pool) and drops those that do not hold, with the outcome as the reason
/// and the SimResult as the dropped verdict's detail. A grasp that does not hold as planned is tried
/// with `search`'s gentler squeezes; the first that holds is kept, and the verdict carries it
/// (GraspVerdict::squeeze: it becomes the grasp's own).
/// A grasp that holds goes on to `then` when given (the pipelines' approach test), whose verdict is
/// returned; otherwise it is kept with its SimResult as the verdict's detail.
std::function<GraspVerdict(const PlannedGrasp&)> heldInSimulation(
    std::shared_ptr<const SimulationModel> model, std::function<GraspVerdict(const PlannedGrasp&)> then = {},
    PhysicsSearch search = {});

class SimulationDataPool;
/// The same over a pool the caller shares (one pool per model serves every planner that uses it).
std::function<GraspVerdict(const PlannedGrasp&)> heldInSimulation(
    std::shared_ptr<SimulationDataPool> pool, std::function<GraspVerdict(const PlannedGrasp&)> then = {},
    PhysicsSearch search = {});

/// Workspaces for one model, handed out to whichever thread asks (no thread keeps one).
class SimulationDataPool {
 public:
  explicit SimulationDataPool(std::shared_ptr<const SimulationModel> model);
  ~SimulationDataPool();
  /// Simulates on a free workspace (made when none is free).
  SimResult simulate(const SimGrasp& grasp);
  const SimulationModel& model() const { return *model_; }

 private:
  std::shared_ptr<const SimulationModel> model_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eigengrasp
