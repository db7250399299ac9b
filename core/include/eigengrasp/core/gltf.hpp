#pragma once
/// \file gltf.hpp
/// Scenes written as glTF 2.0 (one .gltf JSON file with its buffer embedded as base64), for standard
/// viewers and the Khronos validator (0 errors, a test runs it). Metres. glTF is +y up: every document
/// has one root node, "z_up_to_y_up", that turns our z-up frames into glTF's (a −90° turn about x), and
/// everything else hangs below it. Nodes can nest (a robot's links as its kinematic tree) and a document
/// can hold animations (node poses over time, linearly interpolated, rotations by slerp).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/scene.hpp"

namespace eigengrasp {

struct GltfNode {
  std::string name;
  int parent = -1;                                   ///< a node before this one, or −1: the root
  Transform T_parent_node{Transform::Identity()};
  std::shared_ptr<const Mesh> mesh;                  ///< none: a frame only
  Vec3 color{0.7, 0.7, 0.7};                         ///< rgb in [0, 1]
};
/// One node's pose over an animation's times.
struct GltfChannel {
  int node = -1;
  std::vector<Transform> T_parent_node;  ///< one per time
};
struct GltfAnimation {
  std::string name;
  std::vector<double> times;             ///< s, increasing
  std::vector<GltfChannel> channels;
};
struct GltfDocument {
  std::vector<GltfNode> nodes;           ///< parents before children
  std::vector<GltfAnimation> animations;
};

/// Writes the document. Throws InvalidArgument for a node whose parent is not before it, an animation
/// whose times do not increase or whose channels do not match them, or a file that cannot be written.
void saveGltf(const GltfDocument& doc, const std::filesystem::path& path);
/// Every body of the scene, one node each (flat, under the root). Throws as above.
void saveGltf(const Scene& scene, const std::filesystem::path& path);
/// The same document as text.
std::string gltfText(const GltfDocument& doc);

}  // namespace eigengrasp
