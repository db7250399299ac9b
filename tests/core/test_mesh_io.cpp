#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <vector>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

TEST(MeshIo, ycb_meshes_drop_their_degenerate_triangles_and_come_out_closed) {
  // data/README.md: these eight have 2-6 zero-area triangles; the other sixteen none.
  const std::map<std::string, std::size_t> degenerate = {
      {"005_tomato_soup_can", 2}, {"006_mustard_bottle", 2}, {"007_tuna_fish_can", 4}, {"024_bowl", 6},
      {"025_mug", 6}, {"026_sponge", 4}, {"035_power_drill", 2}, {"042_adjustable_wrench", 2}};
  EIGENGRASP_REQUIRE_SHARED("ycb-elpis/ycb");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(test::sharedData() / "ycb-elpis" / "ycb")) {
    const fs::path obj = entry.path() / "google_16k" / "textured.obj";
    if (!fs::exists(obj)) continue;
    const MeshLoadResult r = loadMesh(obj);
    const std::string name = entry.path().filename().string();
    const auto it = degenerate.find(name);
    EXPECT_EQ(r.dropped_degenerate, it == degenerate.end() ? 0u : it->second) << name;
    EXPECT_TRUE(r.closed) << name;
    EXPECT_GT(r.mesh.volume(), 0.0) << name;
    EXPECT_GT(loadMesh(obj, {.assimp_only = true}).welded_vertices, 0u) << name << ": Assimp splits OBJ corners, the loader must weld them";
    ++checked;
  }
  EXPECT_EQ(checked, 24);
}

TEST(MeshIo, the_native_obj_and_stl_readers_give_what_assimp_gives) {
  // Every YCB OBJ and STL in the shared data, and every OBJ and STL the project ships (hands, arm,
  // objects): the same triangles, the same vertices (both read single precision), the same cleaning.
  // Without the shared data, the shipped files alone.
  std::vector<fs::path> files, roots{test::datasets()};
  if (test::haveShared("ycb-elpis/ycb")) roots.push_back(test::sharedData() / "ycb-elpis" / "ycb");
  for (const fs::path& root : roots)
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".obj" || ext == ".stl" || ext == ".STL")) files.push_back(e.path());
    }
  int native = 0;
  for (const fs::path& f : files) {
    std::vector<Vec3> v;
    std::vector<std::array<int, 3>> t;
    native += readNativeMesh(f, 1.0, v, t);
    const MeshLoadResult a = loadMesh(f, {.assimp_only = true});
    const MeshLoadResult b = loadMesh(f);
    ASSERT_EQ(a.mesh.numFaces(), b.mesh.numFaces()) << f;
    ASSERT_EQ(a.mesh.numVertices(), b.mesh.numVertices()) << f;
    EXPECT_EQ(a.dropped_degenerate, b.dropped_degenerate) << f;
    EXPECT_EQ(a.closed, b.closed) << f;
    EXPECT_EQ(a.mesh.faces(), b.mesh.faces()) << f;
    double worst = 0.0;  // in float ulps: Assimp's fast_atof is off by one now and then, from_chars rounds correctly
    for (std::size_t i = 0; i < a.mesh.numVertices(); ++i)
      for (int k = 0; k < 3; ++k) {
        const double x = a.mesh.vertices()[i][k], y = b.mesh.vertices()[i][k];
        worst = std::max(worst, std::abs(x - y) / (std::numeric_limits<float>::epsilon() * std::max({std::abs(x), std::abs(y), 1e-30})));
      }
    EXPECT_LE(worst, 2.0) << f;
  }
  EXPECT_GE(files.size(), roots.size() == 1 ? 20u : 60u);
  EXPECT_EQ(native, static_cast<int>(files.size())) << "some file went to Assimp: the comparison did not test the native reader on it";
  // Polygons are triangulated natively, by ear clipping: a quad in two, and a concave L (area 3) in four
  // triangles that cover it exactly, as Assimp's do (a fan from the first corner would not).
  const auto dir = test::tempDir("native");
  test::writeFile(dir / "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  EXPECT_TRUE(readNativeMesh(dir / "quad.obj", 1.0, v, t));
  EXPECT_EQ(loadMesh(dir / "quad.obj").mesh.numFaces(), 2u);
  test::writeFile(dir / "ell.obj", "v 1 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nv 0 0 0\nf 4 5 6 7 1 2 3\n");
  for (const bool assimp : {false, true}) {
    const Mesh ell = loadMesh(dir / "ell.obj", {.assimp_only = assimp}).mesh;
    double area = 0.0;
    for (const auto& f : ell.faces()) {
      const Vec3 c = (ell.vertices()[f[1]] - ell.vertices()[f[0]]).cross(ell.vertices()[f[2]] - ell.vertices()[f[0]]);
      area += 0.5 * c.norm();
      EXPECT_GT(c.z(), 0.0) << "assimp " << assimp << ": every piece keeps the polygon's winding";
    }
    EXPECT_NEAR(area, 3.0, 1e-9) << "assimp " << assimp;
  }
  // A forward reference names no vertex yet: an error with its line, not a file for Assimp to guess at.
  test::writeFile(dir / "forward.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_THROW(readNativeMesh(dir / "forward.obj", 1.0, v, t), Error);
  test::writeFile(dir / "negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3/1/1 -2/2/2 -1/3/3\n");
  ASSERT_TRUE(readNativeMesh(dir / "negative.obj", 2.0, v, t));
  EXPECT_EQ(t.size(), 1u);
  EXPECT_EQ(v[1], Vec3(2, 0, 0));
}

TEST(MeshIo, stl_and_ply_load) {
  const MeshLoadResult stl = loadMesh(test::datasets() / "arms/panda/meshes/collision/link1.stl");
  EXPECT_GT(stl.mesh.numFaces(), 100u);
  const auto dir = test::tempDir("ply");
  saveMesh(stl.mesh, dir / "mug.ply");
  const MeshLoadResult ply = loadMesh(dir / "mug.ply");
  EXPECT_EQ(ply.mesh.numFaces(), stl.mesh.numFaces());
}

TEST(MeshIo, ply_and_gltf_round_trip_keeps_the_geometry) {
  const Mesh mug = loadMesh(test::datasets() / "objects/mug/mesh.obj").mesh;
  const auto dir = test::tempDir("roundtrip");
  for (const char* name : {"mug.ply", "mug.gltf"}) {
    saveMesh(mug, dir / name);
    const MeshLoadResult back = loadMesh(dir / name);
    EXPECT_EQ(back.mesh.numFaces(), mug.numFaces()) << name;
    EXPECT_EQ(back.mesh.numVertices(), mug.numVertices()) << name;
    EXPECT_TRUE(back.closed) << name;
    EXPECT_NEAR(back.mesh.volume(), mug.volume(), 1e-6 * mug.volume()) << name;  // float storage
  }
}

TEST(MeshIo, scale_option_converts_units) {
  const auto dir = test::tempDir("scale");
  saveMesh(makeBox(Vec3(10, 20, 30)), dir / "box.ply");
  const MeshLoadResult r = loadMesh(dir / "box.ply", {0.001});
  EXPECT_NEAR(r.mesh.volume(), 6000.0 * 1e-9, 1e-12);
}

TEST(MeshIo, missing_file_is_reported_with_its_name) {
  try {
    loadMesh("/nonexistent/thing.obj");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::FileNotFound);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/thing.obj"), std::string::npos);
  }
}

TEST(MeshIo, malformed_files_are_parse_errors) {
  const auto dir = test::tempDir("malformed");
  test::writeFile(dir / "garbage.stl", "solid x\n facet normal 0 0 banana\n");
  test::writeFile(dir / "empty.obj", "");
  test::writeFile(dir / "lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n");
  test::writeFile(dir / "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  for (const char* name : {"garbage.stl", "empty.obj", "lines.obj", "flat.obj"}) {
    try {
      loadMesh(dir / name);
      ADD_FAILURE() << name << " loaded";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::ParseError) << name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos);
    }
  }
}

TEST(MeshIo, unknown_output_format_is_rejected) {
  EXPECT_THROW(saveMesh(makeBox(Vec3::Ones()), test::tempDir("fmt") / "box.xyz"), Error);
}

// Every malformed mesh the bad-input campaign (issue 13) and the fuzzers found, one case each: each is a
// ParseError that names the file and says what is wrong, never a crash, a hang or an allocation as large as
// a header claims.
struct BadMesh {
  const char* name;      // the file's name (its extension picks the reader)
  std::string contents;
  const char* says;      // a part of the message
};
void PrintTo(const BadMesh& b, std::ostream* os) { *os << b.name; }

class MalformedMesh : public ::testing::TestWithParam<BadMesh> {};

TEST_P(MalformedMesh, is_a_parse_error_naming_the_file) {
  const BadMesh& b = GetParam();
  const auto dir = test::tempDir("bad_mesh");
  test::writeFile(dir / b.name, b.contents);
  try {
    loadMesh(dir / b.name);
    FAIL() << b.name << " loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::ParseError) << e.what();
    EXPECT_NE(std::string(e.what()).find(b.name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
  }
}

const std::string kPlyHead = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
const std::string kTri = "0 0 0\n1 0 0\n0 1 0\n";
std::string binaryStl(std::uint32_t count, std::size_t triangles) {
  std::string s(80, ' ');
  s.append(reinterpret_cast<const char*>(&count), 4);
  s.append(50 * triangles, '\0');
  return s;
}

INSTANTIATE_TEST_SUITE_P(
    Campaign, MalformedMesh,
    ::testing::Values(
        BadMesh{"index_out_of_range.ply", kPlyHead + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + kTri + "3 0 1 7\n", "names vertex 7"},
        BadMesh{"negative_index.ply", kPlyHead + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + kTri + "3 0 -1 2\n", "names vertex -1"},
        BadMesh{"ten_million.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 10000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n", "cannot hold"},
        BadMesh{"huge_list.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                                 "property list uint int vertex_indices\nend_header\n" + std::string(12, '\0') + std::string("\xff\xff\xff\x7f", 4), "cannot hold"},
        BadMesh{"no_end_header.ply", kPlyHead, "no end_header"},
        BadMesh{"bad_format.ply", "ply\nformat utf16 1.0\nend_header\n", "unknown format"},
        BadMesh{"two_vertex_faces.ply", kPlyHead + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + kTri + "2 0 1\n", "has 2 vertices"},
        BadMesh{"word_in_data.ply", kPlyHead + "end_header\n0 0 0\n1 zero 0\n0 1 0\n", "not a number"},
        BadMesh{"count_overflow.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999999999999\nend_header\n", "not a count"},
        BadMesh{"truncated.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nv 0.5 0.", "a vertex needs three numbers"},
        BadMesh{"cut_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2", "at least three vertices"},
        BadMesh{"face_index_past_end.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "face index 4 names no vertex"},
        BadMesh{"zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "not a non-zero integer"},
        BadMesh{"nan_vertex.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "NaN or infinite"},
        BadMesh{"cut_binary.stl", binaryStl(1000, 10), "the header says 1000 triangles"},
        BadMesh{"wrapping_binary.stl", binaryStl(0xffffffffu, 1), "the header says 4294967295 triangles"},
        BadMesh{"cut_ascii.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n", "without 'endsolid'"},
        BadMesh{"tiny.stl", "abc", "not an STL file"}));

TEST(MeshIo, ply_meshes_read_natively_as_assimp_reads_them) {
  // Our binary PLY writer (through Assimp) read back by the native reader and by Assimp: the same mesh.
  const Mesh mug = loadMesh(test::datasets() / "objects/mug/mesh.obj").mesh;
  const auto dir = test::tempDir("native_ply");
  saveMesh(mug, dir / "mug.ply");
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  ASSERT_TRUE(readNativeMesh(dir / "mug.ply", 1.0, v, t));
  const MeshLoadResult a = loadMesh(dir / "mug.ply", {.assimp_only = true});
  const MeshLoadResult b = loadMesh(dir / "mug.ply");
  EXPECT_EQ(a.mesh.faces(), b.mesh.faces());
  ASSERT_EQ(a.mesh.numVertices(), b.mesh.numVertices());
  for (std::size_t i = 0; i < a.mesh.numVertices(); ++i) EXPECT_EQ(a.mesh.vertices()[i], b.mesh.vertices()[i]);
  // An ascii PLY with a quad: split into a fan of two triangles.
  test::writeFile(dir / "quad.ply", "ply\nformat ascii 1.0\ncomment a unit square\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                                     "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  ASSERT_TRUE(readNativeMesh(dir / "quad.ply", 1.0, v, t));
  EXPECT_EQ(t.size(), 2u);
}
