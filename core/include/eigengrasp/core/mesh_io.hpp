#pragma once
/// \file mesh_io.hpp
/// Mesh input (OBJ, STL, PLY, DAE, ... through Assimp) and output (PLY, glTF).
#include <array>
#include <cstdint>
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

/// The largest mesh file handed to Assimp (the native readers check every count against the file's size).
constexpr std::uintmax_t kMaxMeshFileBytes = 512ull << 20;

/// Loads a triangle mesh: OBJ, STL and PLY natively, everything else (and OBJ polygons) through Assimp.
/// Vertices at identical positions are merged and zero-area triangles dropped.
/// Throws Error (FileNotFound / ParseError) naming the file: a malformed line (with its number), an index
/// naming no vertex, a count the file cannot hold, a cut-short STL, a non-finite coordinate.
MeshLoadResult loadMesh(const std::filesystem::path& path, const MeshLoadOptions& options = {});

/// The native reader behind loadMesh for OBJ, binary or ASCII STL, and PLY: raw corners (scaled, read in
/// single precision as Assimp reads them) and triangles, before welding. False for a file it leaves to
/// Assimp (another format, an OBJ with polygons); throws ParseError for a malformed one.
bool readNativeMesh(const std::filesystem::path& path, double scale, std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& faces);

/// Output formats Assimp writes for us.
enum class MeshFormat { Ply, Gltf };

/// Writes a mesh; the format is chosen from the extension (.ply, .gltf/.glb) unless given.
void saveMesh(const Mesh& mesh, const std::filesystem::path& path);
void saveMesh(const Mesh& mesh, const std::filesystem::path& path, MeshFormat format);

}  // namespace eigengrasp
