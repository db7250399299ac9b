#pragma once
/// \file targets.hpp
/// Operator targets from a recorded posture: {joint: rad} (and optionally wrist: {x, y, z, theta, phi,
/// roll}) projected onto the hand's eigengrasps, as the paper feeds recorded grasps to the planner
/// (docs/FORMATS.md, target postures).
#include <filesystem>
#include <vector>

#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp {

/// The amplitudes a1…ab of the posture's projection (held to their ranges), and the wrist's variables
/// when given, each with `confidence`. Throws Error naming the file and the key (an unknown joint, a
/// value not a number, σ outside [0, 1]).
std::vector<PlannerTarget> postureTargets(const HandModel& hand, const std::filesystem::path& file, double confidence);

}  // namespace eigengrasp
