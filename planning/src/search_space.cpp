#include "eigengrasp/planning/search_space.hpp"

#include <cmath>
#include <numbers>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

double distanceOutsideApproach(const Transform& A_target, const Transform& A) {
  Vec3 delta = A_target.linear().transpose() * (A.translation() - A_target.translation());
  delta.z() = 0.0;  // motion along the approach is ignored
  const double angle = Eigen::AngleAxisd(A_target.linear().transpose() * A.linear()).angle();
  return std::max(angle / (std::numbers::pi / 4.0), delta.norm() / 0.050);
}

GraspSearchSpace::GraspSearchSpace(const HandModel& hand, const Bounds& b, double margin) {
  const EigengraspSubspace& eg = hand.eigengrasps();
  amplitudes_ = eg.dimension();
  for (int i = 0; i < amplitudes_; ++i) {
    SearchVariable v;
    v.name = std::string("a").append(std::to_string(i + 1));
    v.min = eg.amplitudeMin()[i];
    v.max = eg.amplitudeMax()[i];
    v.value = std::clamp(0.0, v.min, v.max);
    variables_.push_back(v);
    aliases_.push_back(eg.names()[i]);
  }
  const char* axes[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    SearchVariable v;
    v.name = axes[k];
    v.min = b.min[k] - margin;
    v.max = b.max[k] + margin;
    v.value = 0.5 * (v.min + v.max);
    variables_.push_back(v);
    aliases_.emplace_back();
  }
  const double pi = std::numbers::pi;
  variables_.push_back({"theta", 0.0, pi, 0.0, false, false, pi / 2, {}});
  variables_.push_back({"phi", -pi, pi, 0.0, true, false, 0.0, {}});
  variables_.push_back({"roll", -pi, pi, 0.0, true, false, 0.0, {}});
  aliases_.insert(aliases_.end(), 3, std::string());
}

int GraspSearchSpace::index(const std::string& name) const {
  std::string known;
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    if (variables_[i].name == name || (!aliases_[i].empty() && aliases_[i] == name)) return static_cast<int>(i);
    if (i) known.append(", ");
    known.append(variables_[i].name);
  }
  throw Error(ErrorCode::InvalidArgument, "target", "unknown variable '" + name + "' (known: " + known + ")");
}

void GraspSearchSpace::setTarget(const std::string& name, double value, double confidence) {
  const auto i = static_cast<std::size_t>(index(name));
  SearchVariable& v = variables_[i];
  requireFinite(value, "target " + name, "value");
  requireFinite(confidence, "target " + name, "confidence");
  if (confidence < 0.0 || confidence > 1.0)
    throw Error(ErrorCode::InvalidArgument, "target " + name, "confidence σ = " + std::to_string(confidence) + " is outside [0, 1]");
  if (v.circular) value = v.min + std::fmod(std::fmod(value - v.min, v.range()) + v.range(), v.range());
  if (value < v.min || value > v.max)
    throw Error(ErrorCode::InvalidArgument, "target " + name,
                "value " + std::to_string(value) + " is outside [" + std::to_string(v.min) + ", " + std::to_string(v.max) + "]");
  v.target = {true, value, confidence, reachOf(i, confidence)};
}

double GraspSearchSpace::reachOf(std::size_t i, double confidence) const {
  const int w = amplitudes_;
  const double H = static_cast<int>(i) < w       ? region_.amplitude * variables_[i].range()
                   : static_cast<int>(i) < w + 3 ? region_.position
                                                 : region_.angle;
  return (1.0 - confidence) * H;
}

void GraspSearchSpace::setTrustRegion(const TrustRegion& region) {
  if (!(region.amplitude > 0.0) || !(region.position > 0.0) || !(region.angle > 0.0) || !std::isfinite(region.amplitude) ||
      !std::isfinite(region.position) || !std::isfinite(region.angle))
    throw Error(ErrorCode::InvalidArgument, "trust region", "every half-width must be a positive number");
  region_ = region;
  for (std::size_t i = 0; i < variables_.size(); ++i)
    if (variables_[i].target.active) variables_[i].target.reach = reachOf(i, variables_[i].target.confidence);
}

void GraspSearchSpace::clearTargets() {
  for (auto& v : variables_) v.target = {};
}

bool GraspSearchSpace::hasTargets() const {
  for (const auto& v : variables_)
    if (v.target.active) return true;
  return false;
}

Transform GraspSearchSpace::targetPalm(const Transform& T_palm_approach) const {
  std::vector<double> v = values();
  for (std::size_t i = 0; i < v.size(); ++i)
    if (variables_[i].target.active) v[i] = variables_[i].target.value;
  return T_object_palm(v, T_palm_approach);
}

IntentDistance GraspSearchSpace::distanceToIntent(const std::vector<double>& searched, const Transform& T_object_palm_closed,
                                                  const Transform& T_palm_approach) const {
  IntentDistance d;
  const std::size_t n = variables_.size(), w = static_cast<std::size_t>(amplitudes_);
  d.variable.assign(n, std::numeric_limits<double>::quiet_NaN());
  const std::vector<double>& at = searched;
  bool all_position = true, all_angle = true;
  for (std::size_t i = 0; i < n; ++i) {
    const SearchVariable& v = variables_[i];
    if (!v.target.active) {
      if (i >= w && i < w + 3) all_position = false;
      if (i >= w + 3) all_angle = false;
      continue;
    }
    double diff = at[i] - v.target.value;
    if (v.circular) diff = std::remainder(diff, v.range());
    diff = std::abs(diff);
    d.variable[i] = diff / v.range();
    const double ratio = v.target.reach > 0.0 ? diff / v.target.reach : (diff <= 1e-9 * v.range() ? 0.0 : std::numeric_limits<double>::infinity());
    d.worst = std::max(d.worst, ratio);
  }
  d.answers = d.worst <= 1.0 + 1e-9;
  if (all_angle || all_position) {
    const Transform target = targetPalm(T_palm_approach);
    const Transform pre = T_object_palm(searched, T_palm_approach);
    if (all_angle) d.orientation = Eigen::AngleAxisd(target.linear().transpose() * pre.linear()).angle();
    if (all_position && all_angle) {
      d.position = (target.translation() - pre.translation()).norm();
      d.outside_approach = distanceOutsideApproach(target * T_palm_approach, T_object_palm_closed * T_palm_approach);
    } else if (all_position) {
      Vec3 t, v;
      for (std::size_t k = 0; k < 3; ++k) t[static_cast<Eigen::Index>(k)] = variables_[w + k].target.value, v[static_cast<Eigen::Index>(k)] = searched[w + k];
      d.position = (t - v).norm();
    }
  }
  return d;
}

Eigen::VectorXd GraspSearchSpace::amplitudes(const std::vector<double>& values) const {
  Eigen::VectorXd a(amplitudes_);
  for (int i = 0; i < amplitudes_; ++i) a[i] = values[static_cast<std::size_t>(i)];
  return a;
}

Transform GraspSearchSpace::T_object_palm(const std::vector<double>& v, const Transform& T_palm_approach) const {
  const std::size_t w = static_cast<std::size_t>(amplitudes_);
  Transform T = Transform::Identity();
  T.translation() = Vec3(v[w], v[w + 1], v[w + 2]);
  T.linear() = (Eigen::AngleAxisd(v[w + 4], Vec3::UnitZ()) * Eigen::AngleAxisd(v[w + 3], Vec3::UnitY()) *
                Eigen::AngleAxisd(v[w + 5], Vec3::UnitZ()))
                   .toRotationMatrix();
  return T * T_palm_approach.inverse(Eigen::Isometry);
}

std::vector<double> GraspSearchSpace::wristValues(const Transform& T_object_palm, const Transform& T_palm_approach) const {
  const Transform T = T_object_palm * T_palm_approach;
  const Mat3 R = T.linear();
  // ZYZ Euler angles: R = Rz(φ) Ry(θ) Rz(ψ).
  const double theta = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  double phi = std::atan2(R(1, 2), R(0, 2)), psi = std::atan2(R(2, 1), -R(2, 0));
  if (std::sin(theta) < 1e-9) {  // at a pole only φ + ψ is defined
    phi = 0.0;
    psi = std::atan2(R(1, 0), R(0, 0));
  }
  return {T.translation().x(), T.translation().y(), T.translation().z(), theta, phi, psi};
}

std::vector<double> GraspSearchSpace::values() const {
  std::vector<double> out;
  for (const auto& v : variables_) out.push_back(v.value);
  return out;
}

void GraspSearchSpace::setValues(const std::vector<double>& values) {
  if (values.size() != variables_.size()) throw Error(ErrorCode::InvalidArgument, "search space", "wrong number of values");
  for (std::size_t i = 0; i < values.size(); ++i) variables_[i].value = values[i];
}

}  // namespace eigengrasp
