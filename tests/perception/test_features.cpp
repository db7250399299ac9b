// Our normals and FPFH features (perception/src/features.hpp) against PCL's NormalEstimation and
// FPFHEstimation, on the milk carton's scan (shipped in datasets/) at the registration's coarse voxel;
// and the plane geometry the upright hypotheses use (perception/src/planar.hpp).
#include <gtest/gtest.h>

#include <pcl/common/centroid.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>

#include "../../perception/src/features.hpp"
#include "../../perception/src/planar.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

namespace {
pcl::PointCloud<pcl::PointXYZ>::Ptr milkCoarse() {
  const PointCloud milk = loadPointCloud(test::datasets() / "scenes/kinect_milk/models/milk.pcd");
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i : voxelDownsample(milk, 0.01)) {
    const Vec3& p = milk.points[static_cast<std::size_t>(i)];
    cloud->points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  return cloud;
}
}  // namespace

TEST(Features, normals_and_fpfh_match_pcl) {
  const auto cloud = milkCoarse();
  ASSERT_GT(cloud->size(), 200u);
  const double normal_radius = 0.02, feature_radius = 0.04;  // RegistrationOptions' defaults
  // PCL's: normals towards the centroid, turned round (away from it), then FPFH.
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setRadiusSearch(normal_radius);
  Eigen::Vector4f c;
  pcl::compute3DCentroid(*cloud, c);
  ne.setViewPoint(c.x(), c.y(), c.z());
  ne.compute(*normals);
  for (auto& n : normals->points) n.normal_x = -n.normal_x, n.normal_y = -n.normal_y, n.normal_z = -n.normal_z;
  pcl::PointCloud<pcl::FPFHSignature33> pcl_fpfh;
  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fe;
  fe.setInputCloud(cloud);
  fe.setInputNormals(normals);
  fe.setRadiusSearch(feature_radius);
  fe.compute(pcl_fpfh);

  const std::vector<Eigen::Vector3f> ours = detail::normalsOf(cloud, normal_radius);
  ASSERT_EQ(ours.size(), cloud->size());
  int finite = 0;
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const Eigen::Vector3f theirs = normals->points[i].getNormalVector3fMap();
    ASSERT_EQ(ours[i].allFinite(), theirs.allFinite()) << i;
    if (!theirs.allFinite()) continue;
    ++finite;
    EXPECT_GT(ours[i].dot(theirs), 0.9999f) << "normal " << i;
  }
  EXPECT_GT(finite, 0.95 * static_cast<double>(cloud->size()));
  const detail::Features f = detail::fpfhOf(cloud, ours, feature_radius);
  ASSERT_EQ(static_cast<std::size_t>(f.rows()), cloud->size());
  // Where every neighbour has a normal the two agree bin by bin (PCL counts a pair with a NaN normal in
  // the first bin, we leave it out); each third of a histogram sums to 100.
  double worst = 0.0;
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    for (int part = 0; part < 3; ++part) {
      const float sum = f.row(static_cast<Eigen::Index>(i)).segment(11 * part, 11).sum();
      if (sum != 0.0f) {
        EXPECT_NEAR(sum, 100.0f, 1e-2f) << i;
      }
    }
    for (int b = 0; b < 33; ++b) worst = std::max(worst, static_cast<double>(std::abs(f(static_cast<Eigen::Index>(i), b) - pcl_fpfh[i].histogram[b])));
  }
  EXPECT_LT(worst, 0.5) << "largest difference of a bin (of 100)";
  std::printf("largest bin difference %.4f of 100 over %zu points\n", worst, cloud->size());
}

TEST(Planar, a_bowls_one_sided_footprint_gives_its_centre) {
  // A bowl seen from one side: its rim's whole circle (r = 8 cm about (0.3, −0.2)) and, inside, the
  // points of its inner wall and front wall on the near side only. The points' mean is far off the axis;
  // the circle through the footprint's outline is not.
  const Eigen::Vector2d centre(0.3, -0.2);
  std::vector<Eigen::Vector2d> footprint;
  for (int k = 0; k < 90; ++k) {
    const double a = 2.0 * M_PI * k / 90;
    footprint.push_back(centre + 0.08 * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  for (int k = 0; k < 400; ++k) {  // the near half, filled
    const double a = M_PI * (k % 40) / 40.0 - M_PI, r = 0.08 * (k / 40 + 1) / 11.0;
    footprint.push_back(centre + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : footprint) mean += p;
  mean /= static_cast<double>(footprint.size());
  EXPECT_GT((mean - centre).norm(), 0.02);
  const std::vector<Eigen::Vector2d> hull = detail::convexHull2d(footprint);
  EXPECT_LE(hull.size(), 90u);
  for (const auto& p : footprint) EXPECT_TRUE(detail::insideConvex(hull, p + 1e-9 * (centre - p)));
  EXPECT_LT((detail::circleCentre(hull) - centre).norm(), 1e-6);
  // Too few or collinear points pin no circle: their mean.
  const std::vector<Eigen::Vector2d> line{{0, 0}, {1, 0}, {2, 0}};
  EXPECT_LT((detail::circleCentre(line) - Eigen::Vector2d(1, 0)).norm(), 1e-12);
}
