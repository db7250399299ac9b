#pragma once
/// \file gltf.hpp
/// A scene written as glTF 2.0 (one .gltf JSON file with its buffer embedded as base64): one node per
/// body, with its pose, its mesh (positions, normals, triangle indices) and its colour as a PBR material.
/// Metres; glTF's +y up is not imposed: the scene's own frame is written as it is (z up for ours), so a
/// viewer may show it lying on its side unless told the up axis.
#include <filesystem>

#include "eigengrasp/core/scene.hpp"

namespace eigengrasp {

/// Writes every body of the scene. Throws InvalidArgument if the file cannot be written.
void saveGltf(const Scene& scene, const std::filesystem::path& path);

}  // namespace eigengrasp
