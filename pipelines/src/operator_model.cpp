#include "eigengrasp/pipelines/operator_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
// A CyberGlove's joint angles: about 5° per joint (the errors glove surveys report, e.g. Dipietro, Sabatini
// and Dario, "A survey of glove-based systems", IEEE Trans. SMC-C 38(4), 2008). The wrist from a Flock of
// Birds: Ascension's specification, 1.8 mm RMS and 0.5° RMS static accuracy.
constexpr NoiseModel kGlove{"CyberGlove data glove + Flock of Birds magnetic tracker", 5.0 * kDeg, 0.0018, 0.5 * kDeg,
                            "glove ≈ 5° per joint (glove surveys, e.g. Dipietro et al. 2008); tracker 1.8 mm and 0.5° RMS (Ascension's Flock of Birds specification)"};
// A decoded cortical signal: larger, and an assumption of this project, not a measured figure.
constexpr NoiseModel kCortical{"decoded cortical signal", 15.0 * kDeg, 0.02, 10.0 * kDeg,
                               "15° per joint, 20 mm, 10°: an assumption of this project (decoded intent is much noisier than a glove), not a measurement"};
}  // namespace

const NoiseModel& noiseModel(const std::string& name) {
  if (name == "glove") return kGlove;
  if (name == "cortical") return kCortical;
  throw Error(ErrorCode::InvalidArgument, "--operator", "unknown operator '" + name + "' (glove, cortical)");
}

Transform approachPalm(const HandModel& hand, const Mesh& mesh, const Scene& scene, int body, double standoff_min, double standoff_max,
                       std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vec3 c = mesh.centerOfMass();
  const double far = 2.0 * mesh.maxRadius() + 1.0;
  for (int attempt = 0; attempt < 100; ++attempt) {
    Vec3 d(gauss(rng), gauss(rng), gauss(rng));
    if (d.norm() < 1e-9) continue;
    d.normalize();
    if (d.z() > 0.5) continue;  // within 60° of straight up: from beneath the support
    const RayHit hit = scene.castRay({c - far * d, d, 0.0, 2.0 * far}, body);
    if (!hit.hit) continue;
    Vec3 n = hit.normal.normalized();
    if (n.dot(d) > 0.0) n = -n;  // outward, facing the hand
    const Vec3 z = -n;
    const Vec3 helper = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 x = (helper - helper.dot(z) * z).normalized();
    Transform A = Transform::Identity();
    A.linear().col(0) = x;
    A.linear().col(1) = z.cross(x);
    A.linear().col(2) = z;
    A.linear() = A.linear() * Eigen::AngleAxisd(std::numbers::pi * (2.0 * u01(rng) - 1.0), Vec3::UnitZ()).toRotationMatrix();
    A.translation() = hit.point + (standoff_min + (standoff_max - standoff_min) * u01(rng)) * n;
    return A * hand.T_palm_approach().inverse(Eigen::Isometry);
  }
  throw Error(ErrorCode::InvalidArgument, "operator", "no approach ray met the object in 100 draws");
}

Eigen::VectorXd preshape(const HandModel& hand, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const EigengraspSubspace& eg = hand.eigengrasps();
  Eigen::VectorXd a(eg.dimension());
  for (int k = 0; k < eg.dimension(); ++k) {
    const double lo = eg.amplitudeMin()[k], hi = eg.amplitudeMax()[k];
    a[k] = lo + (0.25 + 0.5 * u01(rng)) * (hi - lo);
  }
  return a;
}

OperatorInput measure(const HandModel& hand, const GraspSearchSpace& space, const Transform& T_object_palm, const Eigen::VectorXd& amplitudes,
                      const NoiseModel& noise, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const EigengraspSubspace& eg = hand.eigengrasps();
  Eigen::VectorXd posture = hand.postureFromAmplitudes(amplitudes);
  for (Eigen::Index k = 0; k < posture.size(); ++k) posture[k] += noise.joint * gauss(rng);
  OperatorInput in;
  in.amplitudes = eg.project(posture);
  const auto& vars = space.variables();
  for (int k = 0; k < eg.dimension(); ++k)
    in.amplitudes[k] = std::clamp(in.amplitudes[k], vars[static_cast<std::size_t>(k)].min, vars[static_cast<std::size_t>(k)].max);
  in.T_object_palm = T_object_palm;
  in.T_object_palm.translation() += noise.position * Vec3(gauss(rng), gauss(rng), gauss(rng));
  const Vec3 axis = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
  in.T_object_palm.linear() = Eigen::AngleAxisd(noise.angle * gauss(rng), axis).toRotationMatrix() * T_object_palm.linear();
  const std::vector<double> w = space.wristValues(in.T_object_palm, hand.T_palm_approach());
  in.values.assign(in.amplitudes.data(), in.amplitudes.data() + eg.dimension());
  in.values.insert(in.values.end(), w.begin(), w.end());
  for (std::size_t k = 0; k < in.values.size(); ++k) in.values[k] = std::clamp(in.values[k], vars[k].min, vars[k].max);
  return in;
}

}  // namespace eigengrasp
