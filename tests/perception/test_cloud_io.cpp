// Our PCD and PLY readers against PCL's (pcl::io, which the library no longer links).
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
// What pcl::io gives, with the non-finite points dropped as ours does.
PointCloud viaPcl(const fs::path& f, bool labels) {
  PointCloud out;
  Eigen::Vector4f origin;
  Eigen::Quaternionf q;
  pcl::PCLPointCloud2 blob;
  const int rc = f.extension() == ".pcd" ? pcl::io::loadPCDFile(f.string(), blob, origin, q) : pcl::io::loadPLYFile(f.string(), blob);
  EXPECT_GE(rc, 0) << f;
  if (f.extension() == ".pcd") out.viewpoint = origin.head<3>().cast<double>();
  if (labels) {
    pcl::PointCloud<pcl::PointXYZL> c;
    pcl::fromPCLPointCloud2(blob, c);
    for (const auto& p : c.points)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.points.emplace_back(p.x, p.y, p.z), out.labels.push_back(static_cast<int>(p.label));
  } else {
    pcl::PointCloud<pcl::PointXYZ> c;
    pcl::fromPCLPointCloud2(blob, c);
    for (const auto& p : c.points)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.points.emplace_back(p.x, p.y, p.z);
  }
  return out;
}

void expectSame(const PointCloud& ours, const PointCloud& theirs, const std::string& what) {
  ASSERT_EQ(ours.points.size(), theirs.points.size()) << what;
  EXPECT_EQ(ours.labels, theirs.labels) << what;
  double worst = 0.0;  // in float ulps: binary data is bit for bit; ascii goes through from_chars here, strtof there
  for (std::size_t i = 0; i < ours.points.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double a = ours.points[i][k], b = theirs.points[i][k];
      worst = std::max(worst, std::abs(a - b) / (std::numeric_limits<float>::epsilon() * std::max({std::abs(a), std::abs(b), 1e-30})));
    }
  EXPECT_LE(worst, 1.0) << what;
  EXPECT_LT((ours.viewpoint - theirs.viewpoint).norm(), 1e-6) << what;
}
}  // namespace

TEST(CloudIo, every_shared_pcd_reads_as_pcl_reads_it) {
  EIGENGRASP_REQUIRE_SHARED("pcl");
  int files = 0, compressed = 0, ascii = 0;
  for (const fs::path& root : {test::sharedData() / "pcl", test::sharedData() / "pcl-data", test::sharedData() / "pcl-learning"}) {
    if (!fs::exists(root)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (!e.is_regular_file() || e.path().extension() != ".pcd") continue;
      const PointCloud ours = loadPointCloud(e.path());
      expectSame(ours, viaPcl(e.path(), !ours.labels.empty()), e.path().string());
      std::ifstream in(e.path());
      std::string line;
      while (std::getline(in, line) && line.rfind("DATA", 0) != 0) {}
      compressed += line.find("binary_compressed") != std::string::npos;
      ascii += line.find("ascii") != std::string::npos;
      ++files;
    }
  }
  EXPECT_GE(files, 15);
  EXPECT_GT(compressed, 0);
  EXPECT_GT(ascii, 0);
}

TEST(CloudIo, binary_pcd_and_ply_round_trip_through_pcl) {
  // Our binary PCD writer read back by PCL and by us; PCL's PLY writer (ascii and binary) read by us.
  const PointCloud milk = loadPointCloud(test::datasets() / "scenes/kinect_milk/models/milk.pcd");
  const auto dir = test::tempDir("cloud_io");
  PointCloud seen = milk;
  seen.viewpoint = Vec3(0.1, -0.2, 0.3);
  savePointCloudPcd(seen, dir / "ours.pcd");
  expectSame(loadPointCloud(dir / "ours.pcd"), seen, "ours.pcd");
  expectSame(viaPcl(dir / "ours.pcd", false), seen, "ours.pcd via PCL");
  pcl::PointCloud<pcl::PointXYZL> c;
  for (std::size_t i = 0; i < milk.points.size(); ++i) {
    pcl::PointXYZL p;
    p.x = static_cast<float>(milk.points[i].x()), p.y = static_cast<float>(milk.points[i].y()), p.z = static_cast<float>(milk.points[i].z());
    p.label = static_cast<std::uint32_t>(i % 7);
    c.push_back(p);
  }
  for (const bool binary : {false, true}) {
    const fs::path f = dir / (binary ? "pcl_binary.ply" : "pcl_ascii.ply");
    ASSERT_GE(pcl::io::savePLYFile(f.string(), c, binary), 0);
    const PointCloud back = loadPointCloud(f);
    ASSERT_EQ(back.points.size(), milk.points.size());
    EXPECT_EQ(back.labels.size(), milk.points.size());
    for (std::size_t i = 0; i < back.points.size(); i += 97) {
      EXPECT_LT((back.points[i] - milk.points[i]).norm(), 1e-5) << f;
      EXPECT_EQ(back.labels[i], static_cast<int>(i % 7)) << f;
    }
  }
  ASSERT_GE(pcl::io::savePCDFileBinaryCompressed((dir / "pcl_compressed.pcd").string(), c), 0);
  expectSame(loadPointCloud(dir / "pcl_compressed.pcd"), viaPcl(dir / "pcl_compressed.pcd", true), "PCL's binary_compressed");
}

TEST(CloudIo, malformed_clouds_are_parse_errors_not_crashes) {
  const auto dir = test::tempDir("cloud_bad");
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\n";
  const std::pair<const char*, std::string> cases[] = {
      {"short_binary.pcd", head + "DATA binary\n0123456789"},
      {"short_ascii.pcd", head + "DATA ascii\n1 2 3\n4 5 6\n"},
      {"word_ascii.pcd", head + "DATA ascii\n1 2 3\n4 banana 6\n7 8 9\n"},
      {"bad_lzf.pcd", head + "DATA binary_compressed\n" + std::string("\x08\x00\x00\x00\x24\x00\x00\x00\xff\xff\xff\xff\xff\xff\xff\xff", 16)},
      {"bad_type.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F Q F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"no_xyz.pcd", "FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"mismatch.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"no_header.pcd", "1 2 3\n"},
      {"cut.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nend_header\n0123"},
      {"list.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar int x\nend_header\n1 2\n"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"},
      // The bad-input campaign's: counts that wrap or overflow, and headers that ask for gigabytes.
      {"wrapping_binary.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1537228672809129302\nPOINTS 1537228672809129302\nDATA binary\n0123456789ab"},
      {"huge_points.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1e30\nDATA binary\n0123456789ab"},
      {"huge_ascii.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 40000000\nPOINTS 40000000\nDATA ascii\n1 2 3\n"},
      {"width_times_height.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 40000000\nHEIGHT 40000000\nDATA binary\n0123456789ab"},
      {"negative_points.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS -3\nDATA ascii\n1 2 3\n"},
      {"fraction.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1.5\nDATA ascii\n1 2 3\n"},
      {"lzf_bomb.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100000000\nPOINTS 100000000\nDATA binary_compressed\n" + std::string("\x08\x00\x00\x00\x00\x84\xd7\x17", 8) + "01234567"},
      {"huge_label.pcd", "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 1e20\n"},
      {"ten_million.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 10000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n"},
  };
  for (const auto& [name, text] : cases) {
    test::writeFile(dir / name, text);
    try {
      loadPointCloud(dir / name);
      ADD_FAILURE() << name << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::ParseError) << name << ": " << e.what();
    }
  }
}
