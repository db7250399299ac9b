#pragma once
/// \file data_paths.hpp
/// Finding the shipped datasets/ folder: $EIGENGRASP_DATASETS, then the source tree, then the install prefix.
#include <filesystem>
#include <string>

namespace eigengrasp {

/// The datasets/ directory in use: $EIGENGRASP_DATASETS; else share/eigengrasp/datasets beside the file
/// this code was loaded from (the shared library, the program, the Python module; up to 4 folders up),
/// so an install prefix finds its own datasets wherever it is; else the source tree's; else the
/// configured install path. Throws FileNotFound if none exists.
std::filesystem::path datasetsDir();

/// Resolves a hand given by name ("human20") or by a path to a hand.yaml.
std::filesystem::path resolveHandFile(const std::string& name_or_path);

/// Resolves an arm given by name ("panda") or by a path to an arm.yaml.
std::filesystem::path resolveArmFile(const std::string& name_or_path);

/// Resolves an object given by name ("mug") or by a path to a mesh file.
std::filesystem::path resolveObjectFile(const std::string& name_or_path);

}  // namespace eigengrasp
