// Point-cloud I/O, voxels, the tabletop plane and clusters (PCL), hulls (qhull). One of the two PCL TUs.
#include "eigengrasp/perception/point_cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <cmath>
#include <cstdio>
#include <random>
#include <unordered_map>

#include "eigengrasp/core/error.hpp"
#include "grid_search.hpp"

namespace eigengrasp {

const char* toString(TabletopResult::Status s) {
  switch (s) {
    case TabletopResult::Status::Ok: return "ok";
    case TabletopResult::Status::NoPlane: return "no_plane";
    case TabletopResult::Status::NoObjects: return "no_objects";
  }
  return "?";
}

namespace {
// PCL's readers crash on some malformed files (a PCD without a header segfaults in PCL 1.13): the header is
// checked here first, so a bad file is an error and never a crash.
void checkHeader(const std::filesystem::path& path, const std::string& ext) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::FileNotFound, path.string(), "cannot open");
  std::string line;
  auto fail = [&](const std::string& why) { throw Error(ErrorCode::ParseError, path.string(), why); };
  if (ext == ".ply") {
    if (!std::getline(in, line) || line.rfind("ply", 0) != 0) fail("not a PLY file (no 'ply' magic)");
    long vertices = -1;
    for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
      std::istringstream ss(line);
      std::string a, b;
      ss >> a >> b;
      if (a == "element" && b == "vertex") ss >> vertices;
      if (a == "end_header") {
        if (vertices <= 0) fail("the PLY file has no vertices");
        return;
      }
    }
    fail("PLY header without end_header");
  }
  std::map<std::string, std::vector<std::string>> keys;
  for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key, v;
    ss >> key;
    while (ss >> v) keys[key].push_back(v);
    if (key == "DATA") break;
  }
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"})
    if (!keys.count(k)) fail(std::string("not a PCD file (no ") + k + " in the header)");
  if (keys["SIZE"].size() != keys["FIELDS"].size() || keys["TYPE"].size() != keys["FIELDS"].size())
    fail("PCD header: FIELDS, SIZE and TYPE do not match");
  long points = 0;
  try {
    points = std::stol(keys["POINTS"].at(0));
  } catch (const std::exception&) {
    fail("PCD header: POINTS is not a number");
  }
  if (points <= 0) fail("the cloud is empty (POINTS " + std::to_string(points) + ")");
  const std::string data = keys["DATA"].empty() ? "" : keys["DATA"][0];
  if (data != "ascii" && data != "binary" && data != "binary_compressed") fail("PCD header: unknown DATA '" + data + "'");
}
}  // namespace

PointCloud loadPointCloud(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw Error(ErrorCode::FileNotFound, path.string(), "no such point cloud");
  pcl::PCLPointCloud2 blob;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd" || ext == ".ply") checkHeader(path, ext);
  int rc = -1;
  if (ext == ".pcd") rc = pcl::io::loadPCDFile(path.string(), blob);
  else if (ext == ".ply") rc = pcl::io::loadPLYFile(path.string(), blob);
  else throw Error(ErrorCode::ParseError, path.string(), "not a point cloud format read here (PCD, PLY)");
  if (rc < 0) throw Error(ErrorCode::ParseError, path.string(), "unreadable point cloud");
  bool has_xyz = false, has_label = false;
  for (const auto& f : blob.fields) {
    has_xyz |= f.name == "x";
    has_label |= f.name == "label";
  }
  if (!has_xyz) throw Error(ErrorCode::ParseError, path.string(), "the cloud has no x, y, z fields");
  PointCloud out;
  if (has_label) {
    pcl::PointCloud<pcl::PointXYZL> c;
    pcl::fromPCLPointCloud2(blob, c);
    for (const auto& p : c.points)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
        out.points.emplace_back(p.x, p.y, p.z);
        out.labels.push_back(static_cast<int>(p.label));
      }
  } else {
    pcl::PointCloud<pcl::PointXYZ> c;
    pcl::fromPCLPointCloud2(blob, c);
    for (const auto& p : c.points)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.points.emplace_back(p.x, p.y, p.z);
  }
  if (out.points.empty()) throw Error(ErrorCode::ParseError, path.string(), "the cloud has no finite point (empty, or all NaN)");
  return out;
}

void savePointCloudPcd(const PointCloud& cloud, const std::filesystem::path& path) {
  pcl::PointCloud<pcl::PointXYZ> c;
  for (const auto& p : cloud.points) c.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  c.width = static_cast<std::uint32_t>(c.points.size());
  c.height = 1;
  if (pcl::io::savePCDFileBinary(path.string(), c) < 0) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write");
}

std::vector<int> voxelDownsample(const PointCloud& cloud, double leaf) {
  if (!(leaf > 0.0)) throw Error(ErrorCode::InvalidArgument, "voxel", "the leaf size must be positive");
  struct Cell {
    Vec3 sum{Vec3::Zero()};
    int n = 0;
    int order = 0;
  };
  auto key = [&](const Vec3& p) {
    const long long x = static_cast<long long>(std::floor(p.x() / leaf)), y = static_cast<long long>(std::floor(p.y() / leaf)),
                    z = static_cast<long long>(std::floor(p.z() / leaf));
    return (x * 73856093LL) ^ (y * 19349669LL) ^ (z * 83492791LL) ^ ((x & 0xffff) << 40) ^ ((y & 0xffff) << 20);
  };
  // Hash collisions between distinct voxels only merge two cells: harmless for a downsampling.
  std::unordered_map<long long, Cell> cells;
  cells.reserve(cloud.points.size() / 4 + 16);
  for (const auto& p : cloud.points) {
    auto [it, fresh] = cells.try_emplace(key(p));
    if (fresh) it->second.order = static_cast<int>(cells.size()) - 1;
    it->second.sum += p;
    ++it->second.n;
  }
  std::vector<int> best(cells.size(), -1);
  std::vector<double> dist(cells.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Cell& c = cells.at(key(cloud.points[i]));
    const double d = (cloud.points[i] - c.sum / c.n).squaredNorm();
    if (d < dist[static_cast<std::size_t>(c.order)]) dist[static_cast<std::size_t>(c.order)] = d, best[static_cast<std::size_t>(c.order)] = static_cast<int>(i);
  }
  return best;
}

namespace {
// Andrew's monotone chain: the convex hull, counter-clockwise.
std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}
bool insideConvex(const std::vector<Eigen::Vector2d>& h, const Eigen::Vector2d& q) {
  if (h.size() < 3) return true;  // a degenerate outline does not exclude anything
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % h.size()];
    if ((b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x()) < 0) return false;
  }
  return true;
}
}  // namespace

TabletopResult segmentTabletop(const PointCloud& cloud, const TabletopOptions& o) {
  if (cloud.empty()) throw Error(ErrorCode::InvalidArgument, "tabletop", "the cloud is empty");
  if (!(o.voxel > 0) || !(o.plane_distance > 0) || o.plane_iterations < 1 || !(o.cluster_tolerance > 0) || !(o.max_height > o.min_height) ||
      o.min_cluster_points < 1)
    throw Error(ErrorCode::InvalidArgument, "tabletop", "voxel, plane distance, cluster tolerance and iterations must be positive, max height above min height");
  TabletopResult r;
  r.sample = voxelDownsample(cloud, o.voxel);
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i : r.sample) {
    const Vec3& p = cloud.points[static_cast<std::size_t>(i)];
    pts->points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  pts->width = static_cast<std::uint32_t>(pts->points.size());
  pts->height = 1;
  if (pts->size() < 3) {
    r.reason = "too few points for a plane";
    return r;
  }
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(o.plane_distance);
  seg.setMaxIterations(o.plane_iterations);
  seg.setInputCloud(pts);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeff;
  seg.segment(inliers, coeff);
  r.plane_inliers = static_cast<int>(inliers.indices.size());
  if (coeff.values.size() != 4 || r.plane_inliers < o.min_plane_fraction * static_cast<double>(pts->size())) {
    r.status = TabletopResult::Status::NoPlane;
    r.reason = "no plane holds " + std::to_string(static_cast<int>(100 * o.min_plane_fraction)) + " % of the points (best: " +
               std::to_string(r.plane_inliers) + " of " + std::to_string(pts->size()) + ")";
    return r;
  }
  Vec3 n(coeff.values[0], coeff.values[1], coeff.values[2]);
  double d = coeff.values[3];
  const double len = n.norm();
  n /= len;
  d /= len;
  // The table's top is the side with more points in the object band.
  int above = 0, below = 0;
  for (const auto& p : pts->points) {
    const double s = n.dot(Vec3(p.x, p.y, p.z)) + d;
    above += s > o.min_height && s < o.max_height;
    below += -s > o.min_height && -s < o.max_height;
  }
  if (below > above) n = -n, d = -d;
  r.plane = {n, d};
  // Only what stands on the table: the object points must project inside the table's outline (the 2-D
  // convex hull of the plane's inliers), so walls and clutter beyond its edge are not objects.
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> outline;
  for (int k : inliers.indices) {
    const auto& p = pts->points[static_cast<std::size_t>(k)];
    outline.emplace_back(e1.dot(Vec3(p.x, p.y, p.z)), e2.dot(Vec3(p.x, p.y, p.z)));
  }
  outline = convexHull2d(std::move(outline));
  pcl::PointCloud<pcl::PointXYZ>::Ptr objects(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> object_index;  // into r.sample
  for (std::size_t i = 0; i < pts->size(); ++i) {
    const auto& p = pts->points[i];
    const double s = r.plane.signedDistance(Vec3(p.x, p.y, p.z));
    if (s > o.min_height && s < o.max_height && insideConvex(outline, {e1.dot(Vec3(p.x, p.y, p.z)), e2.dot(Vec3(p.x, p.y, p.z))})) {
      objects->points.push_back(p);
      object_index.push_back(static_cast<int>(i));
    }
  }
  objects->width = static_cast<std::uint32_t>(objects->points.size());
  objects->height = 1;
  r.status = TabletopResult::Status::NoObjects;
  if (objects->empty()) {
    r.reason = "nothing between " + std::to_string(o.min_height) + " and " + std::to_string(o.max_height) + " m above the plane";
    return r;
  }
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new detail::GridSearch(o.cluster_tolerance, true));
  tree->setInputCloud(objects);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(o.cluster_tolerance);
  ec.setMinClusterSize(o.min_cluster_points);
  ec.setMaxClusterSize(o.max_cluster_points);
  ec.setSearchMethod(tree);
  ec.setInputCloud(objects);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);
  for (const auto& c : found) {
    std::vector<int> idx;
    for (int k : c.indices) idx.push_back(r.sample[static_cast<std::size_t>(object_index[static_cast<std::size_t>(k)])]);
    r.clusters.push_back(std::move(idx));
  }
  std::sort(r.clusters.begin(), r.clusters.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  if (r.clusters.empty()) {
    r.reason = std::to_string(objects->size()) + " points above the table, no cluster of " + std::to_string(o.min_cluster_points) + " or more";
    return r;
  }
  r.status = TabletopResult::Status::Ok;
  r.reason = std::to_string(r.clusters.size()) + " objects on a plane of " + std::to_string(r.plane_inliers) + " points";
  return r;
}

Mesh convexHullMesh(const std::vector<Vec3>& points) {
  if (points.size() < 4) throw Error(ErrorCode::InvalidArgument, "convex hull", "fewer than 4 points");
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const auto& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  qhT qh_storage;
  qhT* qh = &qh_storage;
  FILE* null_file = std::fopen("/dev/null", "w");
  qh_zero(qh, null_file);
  char flags[] = "qhull Qt";  // triangulated facets
  const int code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, flags, nullptr, null_file);
  Mesh out;
  if (code == 0) {
    std::vector<Vec3> vertices;
    std::unordered_map<int, int> index;  // qhull point id → our vertex
    std::vector<std::array<int, 3>> faces;
    Vec3 centre = Vec3::Zero();
    for (const auto& p : points) centre += p;
    centre /= static_cast<double>(points.size());
    facetT* facet;
    FORALLfacets {
      std::array<int, 3> f{};
      int k = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        const int id = qh_pointid(qh, vertex->point);
        auto [it, fresh] = index.try_emplace(id, static_cast<int>(vertices.size()));
        if (fresh) vertices.push_back(points[static_cast<std::size_t>(id)]);
        if (k < 3) f[static_cast<std::size_t>(k)] = it->second;
        ++k;
      }
      if (k != 3) continue;
      // Outward: the normal points away from the centre.
      const Vec3 nrm = (vertices[static_cast<std::size_t>(f[1])] - vertices[static_cast<std::size_t>(f[0])]).cross(vertices[static_cast<std::size_t>(f[2])] - vertices[static_cast<std::size_t>(f[0])]);
      if (nrm.dot(vertices[static_cast<std::size_t>(f[0])] - centre) < 0) std::swap(f[1], f[2]);
      faces.push_back(f);
    }
    out = Mesh(std::move(vertices), std::move(faces));
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  std::fclose(null_file);
  if (code != 0 || out.empty()) throw Error(ErrorCode::InvalidArgument, "convex hull", "the points are flat or degenerate (qhull found no hull)");
  return out;
}

PointCloud sampleSurface(const Mesh& mesh, double spacing, unsigned seed) {
  if (mesh.empty() || !(spacing > 0.0)) throw Error(ErrorCode::InvalidArgument, "sample", "empty mesh or spacing ≤ 0");
  const auto& v = mesh.vertices();
  const auto& f = mesh.faces();
  std::vector<double> cumulative;
  double total = 0.0;
  for (const auto& t : f) cumulative.push_back(total += 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm());
  const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(total / (spacing * spacing)));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) - cumulative.begin());
    const auto& t = f[std::min(k, f.size() - 1)];
    double a = u(rng), b = u(rng);
    if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
    out.points.push_back(v[t[0]] + a * (v[t[1]] - v[t[0]]) + b * (v[t[2]] - v[t[0]]));
  }
  return out;
}

}  // namespace eigengrasp
