#include "eigengrasp/hand/hand_state.hpp"

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/hand/hand_scene.hpp"

namespace eigengrasp {

HandState::HandState(const HandModel& model)
    : model_(&model), q_(model.treeConfiguration(model.eigengrasps().origin())), data_(model.tree().makeData()) {
  T_world_link_.resize(model.tree().links().size(), Transform::Identity());
  update();
}

void HandState::setConfiguration(const Eigen::VectorXd& q) {
  if (q.size() != model_->tree().numDofs())
    throw Error(ErrorCode::InvalidArgument, model_->name(), "expected " + std::to_string(model_->tree().numDofs()) + " joint values, got " + std::to_string(q.size()));
  if (!q.allFinite()) throw Error(ErrorCode::InvalidArgument, model_->name(), "joint values contain NaN or infinite values");
  q_ = q.cwiseMax(model_->tree().lowerLimits()).cwiseMin(model_->tree().upperLimits());  // no allocation
  update();
}

void HandState::setPosture(const Eigen::VectorXd& posture) {
  q_ = model_->treeConfiguration(posture);
  update();
}

void HandState::setAmplitudes(const Eigen::VectorXd& a) { setPosture(model_->postureFromAmplitudes(a)); }

void HandState::setPalmPose(const Transform& T_world_palm) {
  if (!T_world_palm.matrix().allFinite()) throw Error(ErrorCode::InvalidArgument, model_->name(), "palm pose is not finite");
  T_world_palm_ = T_world_palm;
  update();
}

void HandState::setAmplitudesAndPalmPose(const Eigen::VectorXd& a, const Transform& T_world_palm) {
  if (!T_world_palm.matrix().allFinite()) throw Error(ErrorCode::InvalidArgument, model_->name(), "palm pose is not finite");
  q_ = model_->treeConfiguration(model_->postureFromAmplitudes(a));
  T_world_palm_ = T_world_palm;
  update();
}

void HandState::update() {
  const KinematicTree& tree = model_->tree();
  tree.forwardKinematics(q_, data_);
  // The palm, not the tree root, is placed in the world.
  const Transform T_world_root = T_world_palm_ * data_.T_root_link[model_->palmLink()].inverse(Eigen::Isometry);
  for (std::size_t l = 0; l < T_world_link_.size(); ++l) T_world_link_[l] = T_world_root * data_.T_root_link[l];
}

Vec3 HandState::contactPosition(int c) const {
  const auto& vc = model_->contacts().at(static_cast<std::size_t>(c));
  return T_world_link_[vc.link] * vc.position;
}

Vec3 HandState::contactNormal(int c) const {
  const auto& vc = model_->contacts().at(static_cast<std::size_t>(c));
  return T_world_link_[vc.link].linear() * vc.normal;
}

HandScene HandScene::build(const HandModel& hand, std::shared_ptr<const Mesh> object, const Transform& T_world_object,
                           bool visual) {
  HandScene hs;
  if (object) {
    hs.object = hs.scene.addBody(std::move(object), T_world_object, "object");
    hs.scene.setColor(hs.object, Vec3(0.35, 0.55, 0.85));
  }
  const auto& links = hand.tree().links();
  hs.link_bodies.assign(links.size(), -1);
  for (std::size_t l = 0; l < links.size(); ++l) {
    const LinkGeometry& g = hand.linkGeometry()[l];
    const auto& mesh = visual ? g.visual : g.collision;
    if (!mesh || mesh->empty()) continue;
    hs.link_bodies[l] = hs.scene.addBody(mesh, Transform::Identity(), links[l].name);
    hs.scene.setColor(hs.link_bodies[l], visual ? g.visual_rgb : Vec3(0.85, 0.65, 0.5));
  }
  return hs;
}

void HandScene::update(const HandState& state) {
  for (std::size_t l = 0; l < link_bodies.size(); ++l)
    if (link_bodies[l] >= 0) scene.setPose(link_bodies[l], state.T_world_link(static_cast<int>(l)));
  scene.commit();
}

}  // namespace eigengrasp
