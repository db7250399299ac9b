// The grid search that stands in for PCL's k-d tree in the perception module (private header).
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "../../perception/src/grid_search.hpp"

using eigengrasp::detail::GridSearch;

// A cloud 0.4 m across holds 20³ cells of 2 cm: the dense cell index. Spread 400 m across (10⁹ cells),
// with each point's neighbours near it: the hash table.
class GridSearchOf : public ::testing::TestWithParam<float> {};

TEST_P(GridSearchOf, nearest_within_reach_and_radius_queries_match_brute_force) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-0.2f, 0.2f);
  std::uniform_int_distribution<int> patch(-500, 500);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  const float spread = GetParam();  // patches of points this far apart, m (0: one patch)
  const pcl::PointXYZ centre(spread * static_cast<float>(patch(rng) / 500.0), 0.0f, 0.0f);
  for (int i = 0; i < 3000; ++i) {
    const float shift = i % 2 == 0 ? 0.0f : spread * static_cast<float>(patch(rng) / 500.0);
    cloud->points.emplace_back(centre.x + u(rng) + shift, u(rng), u(rng));
  }
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  const float reach = 0.02f;
  GridSearch grid(reach, true);
  grid.setInputCloud(cloud);
  auto sq = [](const pcl::PointXYZ& a, const pcl::PointXYZ& b) {
    return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
  };
  for (int q = 0; q < 500; ++q) {
    const pcl::PointXYZ p(centre.x + 1.3f * u(rng), 1.3f * u(rng), 1.3f * u(rng));  // some outside the cloud
    float best = std::numeric_limits<float>::max();
    for (const auto& c : cloud->points) best = std::min(best, sq(p, c));
    pcl::Indices idx;
    std::vector<float> d2;
    ASSERT_EQ(grid.nearestKSearch(p, 1, idx, d2), 1);
    if (best <= reach * reach) {
      EXPECT_FLOAT_EQ(d2[0], best);
      EXPECT_FLOAT_EQ(sq(p, cloud->points[static_cast<std::size_t>(idx[0])]), best);
    } else {
      EXPECT_TRUE(d2[0] == std::numeric_limits<float>::max() || d2[0] >= best);  // nothing within reach
    }
    for (double r : {0.01, 0.02, 0.05, 0.1}) {  // 0.1: past 3 cells, the scan path
      std::set<int> truth;
      for (std::size_t i = 0; i < cloud->size(); ++i)
        if (sq(p, cloud->points[i]) <= static_cast<float>(r * r)) truth.insert(static_cast<int>(i));
      grid.radiusSearch(p, r, idx, d2);
      EXPECT_EQ(std::set<int>(idx.begin(), idx.end()), truth) << "radius " << r;
      EXPECT_TRUE(std::is_sorted(d2.begin(), d2.end()));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(DenseAndHashed, GridSearchOf, ::testing::Values(0.0f, 400.0f));
