#pragma once
/// \file data_paths.hpp
/// Finding the shipped datasets/ folder: $EIGENGRASP_DATASETS, then the source tree, then the install prefix.
#include <filesystem>
#include <string>

namespace eigengrasp {

/// The datasets/ directory in use. Throws FileNotFound if none of the candidates exists.
std::filesystem::path datasetsDir();

/// Resolves a hand given by name ("human20") or by a path to a hand.yaml.
std::filesystem::path resolveHandFile(const std::string& name_or_path);

/// Resolves an arm given by name ("panda") or by a path to an arm.yaml.
std::filesystem::path resolveArmFile(const std::string& name_or_path);

/// Resolves an object given by name ("mug") or by a path to a mesh file.
std::filesystem::path resolveObjectFile(const std::string& name_or_path);

}  // namespace eigengrasp
