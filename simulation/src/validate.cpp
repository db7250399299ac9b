#include "eigengrasp/simulation/validate.hpp"

#include <mutex>
#include <vector>

namespace eigengrasp {

SimGrasp simGrasp(const Transform& T_object_palm, const Eigen::VectorXd& posture, const std::vector<GraspContact>& contacts) {
  SimGrasp s;
  s.T_object_palm = T_object_palm;
  s.grasp = posture;
  for (const GraspContact& c : contacts) s.contacts.push_back({c.link, c.point, c.normal});
  return s;
}

SimGrasp simGrasp(const PlannedGrasp& g) {
  SimGrasp s = simGrasp(g.T_object_palm, g.posture, g.contacts);
  s.pre_grasp =
      g.squeeze.pre_grasp;  // the planner's physics: its own pre-grasp and squeeze (empty: the simulation's recipe)
  s.squeeze = g.squeeze.posture;
  return s;
}

struct SimulationDataPool::Impl {
  std::mutex mutex;
  std::vector<std::unique_ptr<SimulationData>> free;
};

SimulationDataPool::SimulationDataPool(std::shared_ptr<const SimulationModel> model) : model_(std::move(model)), impl_(std::make_unique<Impl>()) {}
SimulationDataPool::~SimulationDataPool() = default;

SimResult SimulationDataPool::simulate(const SimGrasp& grasp) {
  std::unique_ptr<SimulationData> data;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->free.empty()) {
      data = std::move(impl_->free.back());
      impl_->free.pop_back();
    }
  }
  if (!data) data = std::make_unique<SimulationData>(*model_);
  SimResult r = simulateGrasp(*model_, *data, grasp);
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->free.push_back(std::move(data));
  return r;
}

std::function<GraspVerdict(const PlannedGrasp&)> heldInSimulation(std::shared_ptr<const SimulationModel> model,
                                                                  std::function<GraspVerdict(const PlannedGrasp&)> then) {
  return heldInSimulation(std::make_shared<SimulationDataPool>(std::move(model)), std::move(then));
}

std::function<GraspVerdict(const PlannedGrasp&)> heldInSimulation(std::shared_ptr<SimulationDataPool> pool,
                                                                  std::function<GraspVerdict(const PlannedGrasp&)> then) {
  return [pool, then = std::move(then)](const PlannedGrasp& g) -> GraspVerdict {
    SimResult r = pool->simulate(simGrasp(g));
    if (!r.held()) {  // dropped with what the simulation found: a caller tells this drop from others by its type
      std::string why = std::string("not held in simulation (") + toString(r.outcome) + "): " + r.reason;
      return GraspVerdict{false, std::move(why), std::move(r)};
    }
    if (then) return then(g);
    return GraspVerdict::kept(std::move(r));
  };
}

}  // namespace eigengrasp
