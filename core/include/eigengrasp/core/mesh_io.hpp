#pragma once
/// \file mesh_io.hpp
/// Mesh input (OBJ, STL, PLY, DAE, ... through Assimp) and output (PLY, glTF).
#include <filesystem>

#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

struct MeshLoadOptions {
  double scale = 1.0;  ///< multiplies every coordinate (e.g. 0.001 for a file in millimetres)
};

/// What loadMesh found while reading a file.
struct MeshLoadResult {
  Mesh mesh;
  std::size_t dropped_degenerate = 0;  ///< zero-area triangles removed on load
  std::size_t welded_vertices = 0;     ///< duplicate positions merged (OBJ splits them by UV)
  bool closed = false;                 ///< every edge shared by two faces after cleaning
};

/// Loads a triangle mesh. Vertices at identical positions are merged and zero-area triangles dropped.
/// Throws Error (FileNotFound / ParseError) naming the file.
MeshLoadResult loadMesh(const std::filesystem::path& path, const MeshLoadOptions& options = {});

/// Output formats Assimp writes for us.
enum class MeshFormat { Ply, Gltf };

/// Writes a mesh; the format is chosen from the extension (.ply, .gltf/.glb) unless given.
void saveMesh(const Mesh& mesh, const std::filesystem::path& path);
void saveMesh(const Mesh& mesh, const std::filesystem::path& path, MeshFormat format);

}  // namespace eigengrasp
