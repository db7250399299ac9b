#pragma once
// YAML pieces the scene readers share (not installed: no third-party header in a public one).
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "eigengrasp/pipelines/reach_scene.hpp"

namespace eigengrasp {

/// A YAML file; throws FileNotFound ("no such <what> file") or ParseError naming the file.
YAML::Node loadYamlFile(const std::filesystem::path& path, const std::string& what);
/// A pose: {translation: [x, y, z], rpy: [r, p, y]} or {translation, quaternion_wxyz: [w, x, y, z]}; m,
/// rad; a missing node is the identity. Throws ParseError naming the file and key.
Transform yamlPose(const YAML::Node& node, const std::string& file, const std::string& key);
/// {name, mesh: name-or-path | box: [x, y, z], pose} (mesh paths relative to `scene`'s folder).
SceneObject sceneObjectFromYaml(const YAML::Node& node, const std::filesystem::path& scene, const std::string& key);

}  // namespace eigengrasp
