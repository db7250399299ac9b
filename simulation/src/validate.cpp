#include "eigengrasp/simulation/validate.hpp"

#include <mutex>
#include <optional>
#include <vector>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

SimGrasp simGrasp(const Transform& T_object_palm, const Eigen::VectorXd& posture,
                  const std::vector<GraspContact>& contacts) {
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

SimulationDataPool::SimulationDataPool(std::shared_ptr<const SimulationModel> model)
    : model_(std::move(model)), impl_(std::make_unique<Impl>()) {}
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

SqueezePlan gentlerSqueeze(const HandModel& hand, const SqueezePlan& plan, const Eigen::VectorXd& grasp, double start,
                           double press) {
  if (grasp.size() != hand.postureSize() || plan.posture.size() != grasp.size() ||
      plan.pre_grasp.size() != grasp.size())
    throw Error(ErrorCode::InvalidArgument, "squeeze",
                "a squeeze plan without postures that fit the grasp and hand " + hand.name());
  SqueezePlan p = plan;
  p.pre_grasp = grasp + start * (plan.pre_grasp - grasp);
  const Eigen::VectorXd wanted = grasp + press * (plan.posture - grasp);
  p.posture = hand.postureOf(hand.treeConfiguration(wanted));  // within the joint limits
  if ((p.posture - wanted).cwiseAbs().maxCoeff() > 1e-12) p.clamped = true;
  if (p.torques.size()) p.torques *= press;
  for (Vec3& f : p.forces) f *= press;
  p.grip *= press;
  p.margin *= press;
  return p;
}

std::function<GraspVerdict(const PlannedGrasp&)> heldInSimulation(std::shared_ptr<const SimulationModel> model,
                                                                  std::function<GraspVerdict(const PlannedGrasp&)> then,
                                                                  PhysicsSearch search) {
  return heldInSimulation(std::make_shared<SimulationDataPool>(std::move(model)), std::move(then), std::move(search));
}

std::function<GraspVerdict(const PlannedGrasp&)> heldInSimulation(std::shared_ptr<SimulationDataPool> pool,
                                                                  std::function<GraspVerdict(const PlannedGrasp&)> then,
                                                                  PhysicsSearch search) {
  return [pool, then = std::move(then), search = std::move(search)](const PlannedGrasp& g) -> GraspVerdict {
    SimResult r = pool->simulate(simGrasp(g));
    std::optional<PlannedGrasp> found;  // the grasp with the gentler squeeze that held
    const bool searchable =
        g.squeeze.posture.size() == g.posture.size() && g.squeeze.pre_grasp.size() == g.posture.size();
    for (std::size_t k = 0; !r.held() && searchable && k < search.variants.size(); ++k) {
      PlannedGrasp v = g;
      v.squeeze = gentlerSqueeze(pool->model().hand(), g.squeeze, g.posture, search.variants[k].first,
                                 search.variants[k].second);
      SimResult rv = pool->simulate(simGrasp(v));
      if (rv.held()) r = std::move(rv), found = std::move(v);
    }
    if (!r.held()) {  // dropped with what the simulation found: a caller tells this drop from others by its type
      std::string why = std::string("not held in simulation (") + toString(r.outcome) + "): " + r.reason;
      return GraspVerdict{false, std::move(why), std::move(r), std::nullopt};
    }
    GraspVerdict v = then ? then(found ? *found : g) : GraspVerdict::kept(std::move(r));
    if (found && v.keep) v.squeeze = found->squeeze;
    return v;
  };
}

}  // namespace eigengrasp
