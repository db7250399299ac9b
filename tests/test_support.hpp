#pragma once
// Shared helpers for the tests: data locations and random meshes.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

#include "eigengrasp/core/primitives.hpp"

namespace eigengrasp::test {

/// The third-party data (../shared/data beside the clone, or $EIGENGRASP_SHARED_DATA). It is not part of
/// the repository: a test that reads it starts with EIGENGRASP_REQUIRE_SHARED and skips without it.
inline std::filesystem::path sharedData() {
  if (const char* env = std::getenv("EIGENGRASP_SHARED_DATA"); env != nullptr && *env != '\0') return env;
  return EIGENGRASP_SHARED_DATA;
}

/// The annealing steps a test allows a search that should succeed: a bound on work, not on the clock, so
/// a loaded or instrumented machine gives the same verdict (about a minute of steps at worst on 2 cores).
inline constexpr long kTestSteps = 200000;

/// True when `relative` exists under the shared data.
inline bool haveShared(const std::filesystem::path& relative) {
  std::error_code ec;
  return std::filesystem::exists(sharedData() / relative, ec);
}
inline std::filesystem::path datasets() { return EIGENGRASP_DATASETS_DIR; }
/// Small third-party fixtures kept in the repository (tests/data, each folder with its licence).
inline std::filesystem::path fixtures() { return EIGENGRASP_TEST_DATA; }

/// A closed, star-shaped blob: a sphere whose vertices are pushed in or out at random.
inline Mesh randomBlob(std::mt19937& rng, double radius = 1.0, int rings = 10, int segments = 16) {
  Mesh s = makeSphere(radius, rings, segments);
  std::uniform_real_distribution<double> u(0.7, 1.3);
  std::vector<Vec3> v = s.vertices();
  for (auto& p : v) p *= u(rng);
  return Mesh(std::move(v), s.faces());
}

/// An open soup of random triangles inside a cube of half-size `extent`.
inline Mesh randomSoup(std::mt19937& rng, int triangles, double extent = 1.0) {
  std::uniform_real_distribution<double> u(-extent, extent);
  std::uniform_real_distribution<double> small(-0.3 * extent, 0.3 * extent);
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> f;
  for (int t = 0; t < triangles; ++t) {
    const Vec3 c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) v.push_back(c + Vec3(small(rng), small(rng), small(rng)));
    f.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  return Mesh(std::move(v), std::move(f));
}

inline Transform randomPose(std::mt19937& rng, double translation) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  q.normalize();
  return makeTransform(Vec3(u(rng), u(rng), u(rng)) * translation, q.toRotationMatrix());
}

/// A fresh temporary directory for files a test writes.
inline std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("eigengrasp_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline void writeFile(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace eigengrasp::test

/// Skips the calling test with one line when `relative` (a path under the shared data) is missing.
#define EIGENGRASP_REQUIRE_SHARED(relative)                                                                 \
  do {                                                                                                      \
    if (!::eigengrasp::test::haveShared(relative))                                                          \
      GTEST_SKIP() << "needs ../shared/data/" << std::filesystem::path(relative).string()                    \
                   << " (third-party data, not in the repository; set EIGENGRASP_SHARED_DATA to its folder)"; \
  } while (0)
