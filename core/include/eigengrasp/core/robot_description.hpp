#pragma once
/// \file robot_description.hpp
/// Loading a KinematicTree from URDF (urdfdom) or MJCF (MuJoCo's own compiler, mj_loadXML).
#include <filesystem>

#include "eigengrasp/core/kinematic_tree.hpp"

namespace eigengrasp {

/// Loads a URDF. Mesh filenames may be relative or package://pkg/rel (resolved against the URDF's
/// folder and its parents). A missing visual mesh is skipped (the collision mesh is drawn instead); a missing
/// collision mesh is an error. Throws Error naming the file and the problem.
KinematicTree loadUrdf(const std::filesystem::path& path);

/// Loads an MJCF through mj_loadXML and reads the compiled model: bodies, hinge/slide joints and ranges,
/// mesh and primitive geoms (contype|conaffinity ≠ 0 → collision, otherwise visual), joint equality
/// constraints and two-joint fixed tendons as mimic couplings. Free and ball joints are rejected.
KinematicTree loadMjcf(const std::filesystem::path& path);

/// Picks the loader from the file: .urdf → URDF, .xml/.mjcf → MJCF (or URDF if the root tag is <robot>).
KinematicTree loadRobotDescription(const std::filesystem::path& path);

}  // namespace eigengrasp
