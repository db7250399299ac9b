// Our normals and FPFH features (perception/src/features.hpp) against PCL's NormalEstimation and
// FPFHEstimation, on the milk carton's scan (shipped in datasets/) at the registration's coarse voxel;
// and the plane geometry the upright hypotheses use (perception/src/planar.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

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

TEST(Planar, the_hull_of_many_points_is_the_strictly_convex_polygon_of_input_points_that_holds_them_all) {
  // Enough points that the octagon filter drops most of them before the sort: a filled disc, a square's
  // edges (collinear points, and points exactly on the octagon's edges), and a few far points. The hull
  // is the convex hull if its vertices are input points, it turns left at every vertex (strictly: no
  // collinear vertex), and every point lies inside or on it.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> points;
    for (int k = 0; k < 5000; ++k) {
      const Eigen::Vector2d q(u(rng), u(rng));
      if (q.norm() < 1.0) points.push_back(0.3 * q + Eigen::Vector2d(0.5, -0.2));
    }
    for (int k = 0; k <= 100; ++k) {  // the edges of the square [−0.4, 0.4]², 101 points each
      const double t = -0.4 + 0.8 * k / 100.0;
      for (const Eigen::Vector2d& q : {Eigen::Vector2d(t, -0.4), Eigen::Vector2d(0.4, t), Eigen::Vector2d(-t, 0.4), Eigen::Vector2d(-0.4, -t)})
        points.push_back(q);
    }
    for (int k = 0; k < trial % 4; ++k) points.emplace_back(3.0 * u(rng), 3.0 * u(rng));
    std::shuffle(points.begin(), points.end(), rng);
    const std::vector<Eigen::Vector2d> hull = detail::convexHull2d(points);
    ASSERT_GE(hull.size(), 3u);
    for (std::size_t k = 0; k < hull.size(); ++k) {
      EXPECT_TRUE(std::find(points.begin(), points.end(), hull[k]) != points.end()) << "trial " << trial;
      const Eigen::Vector2d a = hull[k], b = hull[(k + 1) % hull.size()], c = hull[(k + 2) % hull.size()];
      EXPECT_GT((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x(), 0.0) << "trial " << trial << ", vertex " << k;
    }
    int outside = 0;
    for (const Eigen::Vector2d& q : points) {
      for (std::size_t k = 0; k < hull.size(); ++k) {
        const Eigen::Vector2d a = hull[k], b = hull[(k + 1) % hull.size()];
        if ((b - a).x() * (q - a).y() - (b - a).y() * (q - a).x() < -1e-12) {
          ++outside;
          break;
        }
      }
    }
    EXPECT_EQ(outside, 0) << "trial " << trial;
  }
}
