#pragma once
/// \file mesh_io.hpp
/// Mesh input (OBJ, STL, PLY, DAE, ... through Assimp) and output (PLY, glTF).
#include <array>
#include <filesystem>
#include <vector>

#include "eigengrasp/core/mesh.hpp"

namespace eigengrasp {

struct MeshLoadOptions {
  double scale = 1.0;  ///< multiplies every coordinate (e.g. 0.001 for a file in millimetres)
  bool assimp_only = false;  ///< skip the native OBJ/STL readers (to compare them with Assimp)
};

/// What loadMesh found while reading a file.
struct MeshLoadResult {
  Mesh mesh;
  std::size_t dropped_degenerate = 0;  ///< zero-area triangles removed on load
  std::size_t welded_vertices = 0;     ///< duplicate positions merged (OBJ splits them by UV)
  bool closed = false;                 ///< every edge shared by two faces after cleaning
};

/// Loads a triangle mesh: triangle OBJ and STL natively, everything else (and OBJ polygons) through Assimp.
/// Vertices at identical positions are merged and zero-area triangles dropped.
/// Throws Error (FileNotFound / ParseError) naming the file.
MeshLoadResult loadMesh(const std::filesystem::path& path, const MeshLoadOptions& options = {});

/// The native reader behind loadMesh for triangle OBJ and binary or ASCII STL: raw corners (scaled, read
/// in single precision as Assimp reads them) and triangles, before welding. False for a file it leaves
/// to Assimp (another format, an OBJ with polygons or forward references, a malformed number).
bool readNativeMesh(const std::filesystem::path& path, double scale, std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& faces);

/// Output formats Assimp writes for us.
enum class MeshFormat { Ply, Gltf };

/// Writes a mesh; the format is chosen from the extension (.ply, .gltf/.glb) unless given.
void saveMesh(const Mesh& mesh, const std::filesystem::path& path);
void saveMesh(const Mesh& mesh, const std::filesystem::path& path, MeshFormat format);

}  // namespace eigengrasp
