#include "eigengrasp/core/scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "eigengrasp/core/error.hpp"
#include "triangle_geometry.hpp"

namespace eigengrasp {
namespace {

struct Body {
  std::shared_ptr<const Mesh> mesh;
  Transform T_world_body{Transform::Identity()};
  Transform T_body_world{Transform::Identity()};
  RTCScene local = nullptr;  // the mesh's BVH in its own frame
  RTCGeometry instance = nullptr;
  std::string name;
  Vec3 rgb{0.7, 0.7, 0.7};
  bool enabled = true;
  bool closed = false;
  Vec3 sphere_center{Vec3::Zero()};  // bounding sphere, local frame
  double sphere_radius = 0.0;
  double scale = 1.0;  // bounds diagonal, for relative tolerances
  Vec3 box_min{Vec3::Zero()}, box_max{Vec3::Zero()};  // axis-aligned bounds, local frame
};

// Does the segment a→b meet the box (slab test)? Used to skip edges before casting them.
bool segmentMeetsBox(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi) {
  double t0 = 0.0, t1 = 1.0;
  const Vec3 d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// What a point query does in the callback: find the nearest triangle, or collect all within the radius.
struct PointQueryContext {
  const Body* body = nullptr;
  Vec3 p_local{Vec3::Zero()};
  bool collect = false;
  double best_d2 = std::numeric_limits<double>::infinity();
  int best_face = -1;
  Vec3 best_point{Vec3::Zero()};
  double collect_radius = 0.0;
  std::vector<int>* collected = nullptr;
  bool any = false;  // stop at the first triangle within the radius
};

bool pointQueryCallback(RTCPointQueryFunctionArguments* args) {
  auto* ctx = static_cast<PointQueryContext*>(args->userPtr);
  const Mesh& mesh = *ctx->body->mesh;
  const auto& f = mesh.faces()[args->primID];
  const auto& v = mesh.vertices();
  // Cheap rejection: the triangle's bounding box is already farther than the best distance.
  const Vec3 lo = v[f[0]].cwiseMin(v[f[1]]).cwiseMin(v[f[2]]);
  const Vec3 hi = v[f[0]].cwiseMax(v[f[1]]).cwiseMax(v[f[2]]);
  const double box_d2 = ((lo - ctx->p_local).cwiseMax(ctx->p_local - hi)).cwiseMax(0.0).squaredNorm();
  if (box_d2 >= (ctx->collect ? ctx->collect_radius * ctx->collect_radius * (1.0 + 1e-12) : ctx->best_d2)) return false;
  const Vec3 q = detail::closestPointOnTriangle(ctx->p_local, v[f[0]], v[f[1]], v[f[2]]);
  const double d2 = (q - ctx->p_local).squaredNorm();
  if (ctx->collect) {
    if (d2 <= ctx->collect_radius * ctx->collect_radius) ctx->collected->push_back(static_cast<int>(args->primID));
    return false;
  }
  if (d2 >= ctx->best_d2) return false;
  ctx->best_d2 = d2;
  ctx->best_face = static_cast<int>(args->primID);
  ctx->best_point = q;
  if (ctx->any) {  // found one: shrink the search to nothing so the traversal ends
    args->query->radius = 0.0f;
    return true;
  }
  // Shrink the float search radius, rounded up so the true nearest triangle is never culled.
  const float r = std::nextafter(static_cast<float>(std::sqrt(d2)), std::numeric_limits<float>::infinity());
  if (r < args->query->radius) {
    args->query->radius = r;
    return true;
  }
  return false;
}

void toFloat3x4(const Transform& T, float out[12]) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) out[c * 3 + r] = static_cast<float>(T.linear()(r, c));
  for (int r = 0; r < 3; ++r) out[9 + r] = static_cast<float>(T.translation()(r));
}

RTCRay makeRay(const Vec3& o, const Vec3& d, double tnear, double tfar) {
  RTCRay ray{};
  ray.org_x = static_cast<float>(o.x());
  ray.org_y = static_cast<float>(o.y());
  ray.org_z = static_cast<float>(o.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = static_cast<float>(tnear);
  ray.tfar = std::isinf(tfar) ? std::numeric_limits<float>::infinity() : static_cast<float>(tfar);
  ray.mask = 0xffffffffu;
  ray.flags = 0;
  ray.time = 0.0f;
  return ray;
}

}  // namespace

// A body at a given pose (its stored one, or one a caller passes for a thread-local query).
struct Posed {
  const Body& b;
  Transform T_wb;
  Transform T_bw;
};

struct Scene::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<Body> bodies;
  bool dirty = true;

  void check(const char* what) const {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) throw Error(ErrorCode::Internal, "embree", std::string(what) + " failed (code " + std::to_string(e) + ")");
  }
  const Body& body(int i) const {
    if (i < 0 || i >= static_cast<int>(bodies.size()))
      throw Error(ErrorCode::InvalidArgument, "scene", "no body " + std::to_string(i));
    return bodies[i];
  }
  Body& body(int i) { return const_cast<Body&>(static_cast<const Impl*>(this)->body(i)); }

  // Exact nearest face within max_distance. (Growing the radius in steps was tried: each rtcPointQuery
  // call has a fixed cost that outweighs the smaller search, see docs/PERFORMANCE.md.)
  PointQueryContext query(const Body& b, const Vec3& p_world, double max_distance) const {
    return queryLocal(b, b.T_body_world * p_world, max_distance);
  }

  PointQueryContext queryLocal(const Body& b, const Vec3& p_local, double max_distance) const {
    PointQueryContext ctx;
    ctx.body = &b;
    ctx.p_local = p_local;
    ctx.best_d2 = std::isinf(max_distance) ? std::numeric_limits<double>::infinity() : max_distance * max_distance;
    // A finite start radius is much faster: no surface point lies farther than the farthest sphere point.
    const double radius = std::min((ctx.p_local - b.sphere_center).norm() + b.sphere_radius, max_distance);
    runPointQuery(b, radius, ctx);
    return ctx;
  }

  // Every triangle of b within `radius` of c_local (local frame).
  std::vector<int> trianglesNear(const Body& b, const Vec3& c_local, double radius) const {
    std::vector<int> out;
    PointQueryContext ctx;
    ctx.body = &b;
    ctx.p_local = c_local;
    ctx.collect = true;
    ctx.collect_radius = radius;
    ctx.collected = &out;
    runPointQuery(b, radius, ctx);
    return out;
  }

  static void runPointQuery(const Body& b, double radius, PointQueryContext& ctx) {
    RTCPointQuery q;
    q.x = static_cast<float>(ctx.p_local.x());
    q.y = static_cast<float>(ctx.p_local.y());
    q.z = static_cast<float>(ctx.p_local.z());
    q.time = 0.0f;
    q.radius = std::nextafter(static_cast<float>(radius), std::numeric_limits<float>::infinity());  // float rounding up
    RTCPointQueryContext qc;
    rtcInitPointQueryContext(&qc);
    rtcPointQuery(b.local, &q, &qc, nullptr, &ctx);
  }

  bool occludedLocal(const Body& b, const Vec3& a_local, const Vec3& b_local) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray = makeRay(a_local, b_local - a_local, 0.0, 1.0);
    rtcOccluded1(b.local, &ctx, &ray);
    return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
  }

  // Ray parity in one direction, local frame; counts every crossing along the ray.
  int crossings(const Body& b, const Vec3& p_local, const Vec3& dir) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    int count = 0;
    float tnear = 0.0f;
    for (int guard = 0; guard < 100000; ++guard) {
      RTCRayHit rh;
      rh.ray = makeRay(p_local, dir, tnear, std::numeric_limits<double>::infinity());
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(b.local, &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
      ++count;
      tnear = std::nextafter(rh.ray.tfar, std::numeric_limits<float>::infinity()) + 1e-7f * static_cast<float>(b.scale);
    }
    return count;
  }

  bool containsLocal(const Body& b, const Vec3& p_local) const {
    if (!b.closed) return false;
    if ((p_local - b.sphere_center).norm() > b.sphere_radius) return false;
    // Majority of three skew directions, so a ray through an edge cannot flip the answer alone.
    static const Vec3 dirs[3] = {Vec3(0.5773, 0.5774, 0.5775).normalized(), Vec3(-0.2673, 0.8018, -0.5345).normalized(),
                                 Vec3(0.8165, -0.4083, 0.4082).normalized()};
    int inside = 0;
    for (const auto& d : dirs) inside += crossings(b, p_local, d) % 2;
    return inside >= 2;
  }

  // Counts edges of `from` (triangles near `into`) that cross the surface of `into`; with `first_only`,
  // stops at the first. An edge that misses `into`'s bounding box (slightly grown) cannot cross it.
  int crossingEdges(const Posed& from, const Posed& into, std::vector<int>& candidate_vertices, bool first_only) const {
    const Transform T_into_from = into.T_bw * from.T_wb;
    const Vec3 c_from = from.T_bw * (into.T_wb * into.b.sphere_center);
    const std::vector<int> tris = trianglesNear(from.b, c_from, into.b.sphere_radius);
    const auto& v = from.b.mesh->vertices();
    const Vec3 grow = Vec3::Constant(1e-6 * into.b.scale);
    const Vec3 lo = into.b.box_min - grow, hi = into.b.box_max + grow;
    int count = 0;
    for (int t : tris) {
      const auto& f = from.b.mesh->faces()[t];
      for (int k = 0; k < 3; ++k) {
        const int i = f[k], j = f[(k + 1) % 3];
        candidate_vertices.push_back(i);
        if (i > j && from.b.closed) continue;  // in a closed mesh each edge appears twice: test once
        const Vec3 a = T_into_from * v[i], b = T_into_from * v[j];
        if (!segmentMeetsBox(a, b, lo, hi)) continue;
        if (occludedLocal(into.b, a, b)) {
          ++count;
          if (first_only) return count;
        }
      }
    }
    return count;
  }

  CollisionResult collide(const Posed& A, const Posed& B, bool with_depth) const;
};

Scene::Scene() : impl_(std::make_unique<Impl>()) {
  // One build thread: TBB workers left spinning after a build steal the core the queries run on.
  impl_->device = rtcNewDevice("threads=1");
  if (impl_->device == nullptr) throw Error(ErrorCode::Internal, "embree", "could not create a device");
  impl_->top = rtcNewScene(impl_->device);
}

Scene::~Scene() {
  if (!impl_) return;
  for (auto& b : impl_->bodies) {
    if (b.instance) rtcReleaseGeometry(b.instance);
    if (b.local) rtcReleaseScene(b.local);
  }
  if (impl_->top) rtcReleaseScene(impl_->top);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

int Scene::addBody(std::shared_ptr<const Mesh> mesh, const Transform& T_world_body, std::string name) {
  if (!mesh || mesh->empty()) throw Error(ErrorCode::InvalidArgument, "scene", "body '" + name + "' has an empty mesh");
  Impl& m = *impl_;
  Body b;
  b.mesh = std::move(mesh);
  b.name = std::move(name);
  b.closed = b.mesh->closed();
  const Bounds bb = b.mesh->bounds();
  b.sphere_center = bb.center();
  for (const auto& p : b.mesh->vertices()) b.sphere_radius = std::max(b.sphere_radius, (p - b.sphere_center).norm());
  b.sphere_radius *= 1.0 + 1e-9;
  b.scale = std::max(bb.size().norm(), 1e-9);
  b.box_min = bb.min;
  b.box_max = bb.max;

  RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), b.mesh->numVertices()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), b.mesh->numFaces()));
  if (vb == nullptr || ib == nullptr) throw Error(ErrorCode::Internal, "embree", "could not allocate buffers");
  for (std::size_t i = 0; i < b.mesh->numVertices(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(b.mesh->vertices()[i][k]);
  for (std::size_t i = 0; i < b.mesh->numFaces(); ++i)
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(b.mesh->faces()[i][k]);
  rtcSetGeometryPointQueryFunction(geom, pointQueryCallback);
  rtcCommitGeometry(geom);
  b.local = rtcNewScene(m.device);
  rtcSetSceneFlags(b.local, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(b.local, RTC_BUILD_QUALITY_HIGH);
  rtcAttachGeometry(b.local, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(b.local);

  b.instance = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(b.instance, b.local);
  const int id = static_cast<int>(m.bodies.size());
  rtcAttachGeometryByID(m.top, b.instance, static_cast<unsigned>(id));
  m.check("building a body BVH");
  m.bodies.push_back(std::move(b));
  setPose(id, T_world_body);
  return id;
}

void Scene::setPose(int body, const Transform& T_world_body) {
  if (!T_world_body.matrix().allFinite()) throw Error(ErrorCode::InvalidArgument, "scene", "pose of body " + std::to_string(body) + " is not finite");
  Body& b = impl_->body(body);
  b.T_world_body = T_world_body;
  b.T_body_world = T_world_body.inverse(Eigen::Isometry);
  impl_->dirty = true;
}

const Transform& Scene::pose(int body) const { return impl_->body(body).T_world_body; }
void Scene::setEnabled(int body, bool enabled) {
  impl_->body(body).enabled = enabled;
  impl_->dirty = true;
}
bool Scene::enabled(int body) const { return impl_->body(body).enabled; }
void Scene::setColor(int body, const Vec3& rgb) { impl_->body(body).rgb = rgb.cwiseMax(0.0).cwiseMin(1.0); }
const Vec3& Scene::color(int body) const { return impl_->body(body).rgb; }
const std::string& Scene::name(int body) const { return impl_->body(body).name; }
const Mesh& Scene::mesh(int body) const { return *impl_->body(body).mesh; }
int Scene::numBodies() const { return static_cast<int>(impl_->bodies.size()); }

Bounds Scene::bounds() const {
  Bounds out;
  bool first = true;
  for (const auto& b : impl_->bodies) {
    if (!b.enabled) continue;
    for (const auto& p : b.mesh->vertices()) {
      const Vec3 w = b.T_world_body * p;
      if (first) {
        out.min = out.max = w;
        first = false;
      }
      out.min = out.min.cwiseMin(w);
      out.max = out.max.cwiseMax(w);
    }
  }
  return out;
}

void Scene::commit() {
  Impl& m = *impl_;
  for (auto& b : m.bodies) {
    float xf[12];
    toFloat3x4(b.T_world_body, xf);
    rtcSetGeometryTransform(b.instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xf);
    if (b.enabled) rtcEnableGeometry(b.instance); else rtcDisableGeometry(b.instance);
    rtcCommitGeometry(b.instance);
  }
  rtcCommitScene(m.top);
  m.check("committing the scene");
  m.dirty = false;
}

ClosestPoint Scene::closestPoint(const Vec3& p_world, int body, double max_distance) const {
  if (!p_world.allFinite()) throw Error(ErrorCode::InvalidArgument, "scene", "closest-point query at a non-finite point");
  const Body& b = impl_->body(body);
  const PointQueryContext ctx = impl_->query(b, p_world, max_distance);
  ClosestPoint out;
  if (ctx.best_face < 0) return out;
  out.found = true;
  out.point = b.T_world_body * ctx.best_point;
  out.normal = b.T_world_body.linear() * b.mesh->faceNormals()[ctx.best_face];
  out.distance = std::sqrt(ctx.best_d2);
  out.body = body;
  out.face = ctx.best_face;
  return out;
}

bool Scene::anyWithin(const Vec3& p_world, int body, double radius) const {
  const Body& b = impl_->body(body);
  PointQueryContext ctx;
  ctx.body = &b;
  ctx.p_local = b.T_body_world * p_world;
  ctx.best_d2 = radius * radius;
  ctx.any = true;
  impl_->runPointQuery(b, radius, ctx);
  return ctx.best_face >= 0;
}

ClosestPoint Scene::closestPointAny(const Vec3& p_world, double max_distance) const {
  ClosestPoint best;
  for (int i = 0; i < numBodies(); ++i) {
    if (!impl_->bodies[i].enabled) continue;
    const ClosestPoint c = closestPoint(p_world, i, std::min(max_distance, best.distance));
    if (c.found && c.distance < best.distance) best = c;
  }
  return best;
}

namespace {
// Recomputes a hit in double on the triangle Embree chose.
RayHit refineHit(const std::vector<Body>& bodies, const Ray& ray, unsigned inst, unsigned prim, float t_float) {
  RayHit h;
  const Body& b = bodies[inst];
  const auto& f = b.mesh->faces()[prim];
  const auto& v = b.mesh->vertices();
  const Vec3 o = b.T_body_world * ray.origin;
  const Vec3 d = b.T_body_world.linear() * ray.direction;
  const Vec3 n = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]);
  const double denom = n.dot(d);
  h.hit = true;
  h.t = std::abs(denom) > 0.0 ? n.dot(v[f[0]] - o) / denom : static_cast<double>(t_float);
  h.point = ray.origin + h.t * ray.direction;
  h.normal = b.T_world_body.linear() * b.mesh->faceNormals()[prim];
  h.body = static_cast<int>(inst);
  h.face = static_cast<int>(prim);
  return h;
}
}  // namespace

RayHit Scene::castRay(const Ray& ray) const {
  if (impl_->dirty) throw Error(ErrorCode::InvalidArgument, "scene", "ray query before commit()");
  if (!ray.origin.allFinite() || !ray.direction.allFinite()) throw Error(ErrorCode::InvalidArgument, "scene", "ray is not finite");
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray = makeRay(ray.origin, ray.direction, ray.tnear, ray.tfar);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->top, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
  return refineHit(impl_->bodies, ray, rh.hit.instID[0], rh.hit.primID, rh.ray.tfar);
}

RayHit Scene::castRay(const Ray& ray, int body) const {
  const Body& b = impl_->body(body);
  if (!ray.origin.allFinite() || !ray.direction.allFinite()) throw Error(ErrorCode::InvalidArgument, "scene", "ray is not finite");
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray = makeRay(b.T_body_world * ray.origin, b.T_body_world.linear() * ray.direction, ray.tnear, ray.tfar);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(b.local, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
  return refineHit(impl_->bodies, ray, static_cast<unsigned>(body), rh.hit.primID, rh.ray.tfar);
}

void Scene::castRays(std::span<const Ray> rays, std::span<RayHit> hits) const {
  if (impl_->dirty) throw Error(ErrorCode::InvalidArgument, "scene", "ray query before commit()");
  if (rays.size() != hits.size()) throw Error(ErrorCode::InvalidArgument, "scene", "castRays: rays and hits differ in size");
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[16];
  for (std::size_t start = 0; start < rays.size(); start += 16) {
    const std::size_t n = std::min<std::size_t>(16, rays.size() - start);
    for (std::size_t k = 0; k < 16; ++k) {
      valid[k] = k < n ? -1 : 0;
      const Ray& r = rays[start + std::min(k, n - 1)];
      const RTCRay one = makeRay(r.origin, r.direction, r.tnear, r.tfar);
      packet.ray.org_x[k] = one.org_x;
      packet.ray.org_y[k] = one.org_y;
      packet.ray.org_z[k] = one.org_z;
      packet.ray.dir_x[k] = one.dir_x;
      packet.ray.dir_y[k] = one.dir_y;
      packet.ray.dir_z[k] = one.dir_z;
      packet.ray.tnear[k] = one.tnear;
      packet.ray.tfar[k] = one.tfar;
      packet.ray.mask[k] = one.mask;
      packet.ray.time[k] = 0.0f;
      packet.ray.flags[k] = 0;
      packet.ray.id[k] = static_cast<unsigned>(k);
      packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_->top, &ctx, &packet);
    for (std::size_t k = 0; k < n; ++k) {
      hits[start + k] = packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID
                            ? RayHit{}
                            : refineHit(impl_->bodies, rays[start + k], packet.hit.instID[0][k], packet.hit.primID[k],
                                        packet.ray.tfar[k]);
    }
  }
}

bool Scene::segmentHits(const Vec3& a_world, const Vec3& b_world, int body) const {
  const Body& b = impl_->body(body);
  return impl_->occludedLocal(b, b.T_body_world * a_world, b.T_body_world * b_world);
}

bool Scene::contains(int body, const Vec3& p_world) const {
  const Body& b = impl_->body(body);
  return impl_->containsLocal(b, b.T_body_world * p_world);
}

CollisionResult Scene::collide(int body_a, int body_b, bool with_depth) const {
  const Body& A = impl_->body(body_a);
  const Body& B = impl_->body(body_b);
  return impl_->collide({A, A.T_world_body, A.T_body_world}, {B, B.T_world_body, B.T_body_world}, with_depth);
}

CollisionResult Scene::collide(int body_a, const Transform& T_world_a, int body_b, bool with_depth) const {
  if (!T_world_a.matrix().allFinite()) throw Error(ErrorCode::InvalidArgument, "scene", "collision pose is not finite");
  const Body& A = impl_->body(body_a);
  const Body& B = impl_->body(body_b);
  return impl_->collide({A, T_world_a, T_world_a.inverse(Eigen::Isometry)}, {B, B.T_world_body, B.T_body_world}, with_depth);
}

CollisionResult Scene::Impl::collide(const Posed& A, const Posed& B, bool with_depth) const {
  CollisionResult out;
  const Vec3 ca = A.T_wb * A.b.sphere_center;
  const Vec3 cb = B.T_wb * B.b.sphere_center;
  if ((ca - cb).norm() > A.b.sphere_radius + B.b.sphere_radius) return out;
  std::vector<int> near_a, near_b;
  auto allVertices = [](const Body& b) {
    std::vector<int> v(b.mesh->numVertices());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<int>(i);
    return v;
  };
  // If one body's bounding sphere holds none of the other's surface, the surfaces cannot cross and the
  // bodies collide only if that sphere lies wholly inside the other body: one point query decides.
  const bool a_clear = queryLocal(B.b, B.T_bw * ca, A.b.sphere_radius).best_face < 0;
  const bool b_clear = !a_clear && queryLocal(A.b, A.T_bw * cb, B.b.sphere_radius).best_face < 0;
  if (a_clear || b_clear) {
    out.colliding = a_clear ? containsLocal(B.b, B.T_bw * ca) : containsLocal(A.b, A.T_bw * cb);
    if (!out.colliding) return out;
    near_a = allVertices(A.b);
    near_b = allVertices(B.b);
  } else {
    // Without the depth, the first crossing edge decides; the smaller body's edges go first.
    const bool a_first = A.b.mesh->numFaces() <= B.b.mesh->numFaces();
    const Posed& P = a_first ? A : B;
    const Posed& Q = a_first ? B : A;
    std::vector<int>& near_p = a_first ? near_a : near_b;
    std::vector<int>& near_q = a_first ? near_b : near_a;
    out.crossing_edges = crossingEdges(P, Q, near_p, !with_depth);
    if (with_depth || out.crossing_edges == 0) out.crossing_edges += crossingEdges(Q, P, near_q, !with_depth);
    out.colliding = out.crossing_edges > 0;
    if (!out.colliding) {
      // No surfaces cross: either apart, or one body wholly inside the other.
      const Vec3 a0 = B.T_bw * (A.T_wb * A.b.mesh->vertices()[0]);
      const Vec3 b0 = A.T_bw * (B.T_wb * B.b.mesh->vertices()[0]);
      out.colliding = containsLocal(B.b, a0) || containsLocal(A.b, b0);
      if (out.colliding) {
        near_a = allVertices(A.b);
        near_b = allVertices(B.b);
      }
    }
  }
  if (!out.colliding || !with_depth) return out;
  auto depth = [&](const Posed& from, const std::vector<int>& verts, const Posed& into) {
    double d = 0.0;
    std::vector<int> sorted = verts;
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    for (int i : sorted) {
      const Vec3 local = into.T_bw * (from.T_wb * from.b.mesh->vertices()[i]);
      if (!containsLocal(into.b, local)) continue;
      d = std::max(d, queryLocal(into.b, local, std::numeric_limits<double>::infinity()).best_d2);
    }
    return std::sqrt(d);
  };
  out.penetration_depth = std::max(depth(A, near_a, B), depth(B, near_b, A));
  return out;
}

}  // namespace eigengrasp
