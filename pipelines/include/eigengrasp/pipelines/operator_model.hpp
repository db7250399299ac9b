#pragma once
/// \file operator_model.hpp
/// A generative model of an operator's input, for the experiments and the live-loop benchmark: inputs the
/// planner did not make (docs/ONLINE.md, "Operators"). A person approaches the object from one of its
/// graspable sides with the palm facing the surface, preshapes the hand, and the sensors (a data glove
/// and a magnetic tracker, or a cortical decoder) report it with their noise.
#include <random>
#include <string>
#include <vector>

#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/planning/search_space.hpp"

namespace eigengrasp {

/// What an operator's measurement adds, with its source.
struct NoiseModel {
  const char* name;
  double joint = 0.0;     ///< rad per posture joint (σ of a Gaussian)
  double position = 0.0;  ///< m per axis
  double angle = 0.0;     ///< rad, a rotation about a random axis
  const char* source;
};
/// "glove" (a CyberGlove and a Flock of Birds) or "cortical"; throws InvalidArgument naming --operator.
const NoiseModel& noiseModel(const std::string& name);

/// A palm pose as a person approaches: an approach direction uniform over the graspable sides (any but
/// within 60° of straight up, from beneath the support), the palm facing the surface where the ray
/// through the centre of mass meets it (approach axis along the inward normal), at a standoff drawn in
/// [standoff_min, standoff_max] m, at a random roll. `body` is the object in `scene` (at the identity).
/// Throws if no ray meets the object in 100 draws.
Transform approachPalm(const HandModel& hand, const Mesh& mesh, const Scene& scene, int body, double standoff_min, double standoff_max,
                       std::mt19937_64& rng);
/// A preshape: each eigengrasp amplitude from the central half of its range (a person's preshape is
/// seldom at a limit).
Eigen::VectorXd preshape(const HandModel& hand, std::mt19937_64& rng);

/// An operator's input as the sensors report it.
struct OperatorInput {
  Transform T_object_palm{Transform::Identity()};  ///< measured (noisy)
  Eigen::VectorXd amplitudes;                       ///< the measured posture projected onto the subspace, held to the ranges
  std::vector<double> values;                       ///< the search variables of that input, held to their ranges
};
/// Adds the noise: per joint on the posture the amplitudes give (then projected back onto the subspace,
/// as a glove's reading is), per axis and about a random axis on the palm.
OperatorInput measure(const HandModel& hand, const GraspSearchSpace& space, const Transform& T_object_palm, const Eigen::VectorXd& amplitudes,
                      const NoiseModel& noise, std::mt19937_64& rng);

}  // namespace eigengrasp
