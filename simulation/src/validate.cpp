#include "eigengrasp/simulation/validate.hpp"

#include <mutex>
#include <vector>

namespace eigengrasp {

SimGrasp simGrasp(const PlannedGrasp& g) { return {g.T_object_palm, Eigen::VectorXd(), g.posture}; }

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
  auto pool = std::make_shared<SimulationDataPool>(std::move(model));
  return [pool, then = std::move(then)](const PlannedGrasp& g) -> GraspVerdict {
    SimResult r = pool->simulate(simGrasp(g));
    if (!r.held()) return GraspVerdict::dropped(std::string("not held in simulation (") + toString(r.outcome) + "): " + r.reason);
    if (then) return then(g);
    return GraspVerdict::kept(std::move(r));
  };
}

}  // namespace eigengrasp
