#include "eigengrasp/perception/verify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

namespace {
// Azimuth about the view's y axis (0 along +z, a Kinect's optical axis) and elevation towards +y.
void angles(const Vec3& d, double& az, double& el) {
  az = std::atan2(d.x(), d.z());
  el = std::atan2(d.y(), std::hypot(d.x(), d.z()));
}
constexpr int kMaxBins = 4000;  // per axis: the image stays bounded whatever the cloud's spread
}  // namespace

const char* toString(PoseCheckStatus status) {
  switch (status) {
    case PoseCheckStatus::Confirmed: return "confirmed";
    case PoseCheckStatus::FreeSpaceViolation: return "free_space_violation";
    case PoseCheckStatus::Unsupported: return "unsupported";
    case PoseCheckStatus::NotInView: return "not_in_view";
    case PoseCheckStatus::InsideSupport: return "inside_support";
  }
  return "?";
}

RangeImage::RangeImage(const PointCloud& cloud, double bin) : viewpoint_(cloud.viewpoint) {
  if (cloud.empty()) throw Error(ErrorCode::InvalidArgument, "range image", "an empty cloud");
  if (!(bin >= 1e-4 && bin <= 0.1)) throw Error(ErrorCode::InvalidArgument, "range image", "bin must be in [1e-4, 0.1] rad");
  // Each point's angles once (they are most of the image's cost), for its extent and then its bin.
  std::vector<std::array<double, 2>> dir(cloud.points.size());
  double az_lo = std::numeric_limits<double>::infinity(), az_hi = -az_lo, el_lo = az_lo, el_hi = -az_lo;
  for (std::size_t i = 0; i < dir.size(); ++i) {
    auto& [az, el] = dir[i];
    angles(cloud.points[i] - viewpoint_, az, el);
    az_lo = std::min(az_lo, az), az_hi = std::max(az_hi, az), el_lo = std::min(el_lo, el), el_hi = std::max(el_hi, el);
  }
  bin_ = std::max({bin, (az_hi - az_lo) / kMaxBins, (el_hi - el_lo) / kMaxBins});
  az0_ = az_lo - bin_, el0_ = el_lo - bin_;
  width_ = static_cast<int>(std::ceil((az_hi - az0_) / bin_)) + 2;
  height_ = static_cast<int>(std::ceil((el_hi - el0_) / bin_)) + 2;
  ranges_.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < dir.size(); ++i) {
    int u, v;
    if (!binOfAngles(dir[i][0], dir[i][1], u, v)) continue;
    float& r = ranges_[static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u)];
    const float n = static_cast<float>((cloud.points[i] - viewpoint_).norm());
    if (!(r <= n)) r = n;  // NaN or farther: the nearest point wins
  }
}

bool RangeImage::binOfAngles(double az, double el, int& u, int& v) const {
  u = static_cast<int>(std::floor((az - az0_) / bin_));
  v = static_cast<int>(std::floor((el - el0_) / bin_));
  return u >= 0 && v >= 0 && u < width_ && v < height_;
}

bool RangeImage::binOf(const Vec3& direction, int& u, int& v) const {
  double az, el;
  angles(direction, az, el);
  return binOfAngles(az, el, u, v);
}

Vec3 RangeImage::direction(int u, int v) const {
  const double az = az0_ + (u + 0.5) * bin_, el = el0_ + (v + 0.5) * bin_;
  return {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
}

double RangeImage::range(const Vec3& direction) const {
  int u, v;
  return binOf(direction, u, v) ? at(u, v) : std::numeric_limits<double>::quiet_NaN();
}

PoseVerifier::PoseVerifier(std::shared_ptr<const Mesh> model) : model_(std::move(model)) {
  if (!model_ || model_->empty()) throw Error(ErrorCode::InvalidArgument, "pose check", "an empty model mesh");
  body_ = scene_.addBody(model_, Transform::Identity(), "model");
  scene_.commit();
}

PoseVerifier::PoseVerifier(const PointCloud& model) : points_(model.points) {
  if (points_.empty()) throw Error(ErrorCode::InvalidArgument, "pose check", "an empty model cloud");
}

namespace {
// One model range against the observed one in its bin.
void judge(PoseCheck& c, double model_range, double observed, const PoseCheckOptions& o) {
  ++c.rays;
  if (std::isnan(observed)) {
    ++c.unobserved;
    return;
  }
  const double tol = o.tolerance + o.tolerance_r2 * model_range * model_range;
  if (observed > model_range + tol) ++c.violating;
  else if (observed >= model_range - tol) ++c.supported;
  else ++c.occluded;
}

void conclude(PoseCheck& c, const PoseCheckOptions& o) {
  const int judged = c.supported + c.violating;
  c.confidence = judged > 0 ? static_cast<double>(c.supported) / judged : 0.0;
  const double violation = judged > 0 ? static_cast<double>(c.violating) / judged : 0.0;
  if (c.rays == 0) {
    c.status = PoseCheckStatus::NotInView;
    c.reason = "the placed model lies outside the view";
  } else if (judged > 0 && violation > o.max_violation) {
    c.status = PoseCheckStatus::FreeSpaceViolation;
    c.reason = "free-space violation: the sensor saw through the placed model on " + std::to_string(static_cast<int>(std::lround(100 * violation))) +
               " % of its observable rays (at most " + std::to_string(static_cast<int>(std::lround(100 * o.max_violation))) + " %)";
  } else if (c.supported < o.min_supported) {
    c.status = PoseCheckStatus::Unsupported;
    c.reason = "the view confirms only " + std::to_string(c.supported) + " rays of the placed model (at least " + std::to_string(o.min_supported) + ")";
  } else {
    c.status = PoseCheckStatus::Confirmed;
    c.reason = "the view confirms " + std::to_string(static_cast<int>(std::lround(100 * c.confidence))) + " % of the model's observable rays";
  }
}
}  // namespace

PoseCheck PoseVerifier::check(const RangeImage& view, const Transform& T_view_model, const PoseCheckOptions& o) const {
  PoseCheck c;
  if (!model_) {
    for (const Vec3& p : points_) {
      const Vec3 d = T_view_model * p - view.viewpoint();
      int u, v;
      if (view.binOf(d, u, v)) judge(c, d.norm(), view.at(u, v), o);
    }
    conclude(c, o);
    return c;
  }
  // The model's angular footprint: the bins its vertices fall in (and one around).
  int u_lo = view.width(), u_hi = -1, v_lo = view.height(), v_hi = -1;
  for (const Vec3& p : model_->vertices()) {
    int u, v;
    view.binOf(T_view_model * p - view.viewpoint(), u, v);
    u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u), v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
  }
  u_lo = std::max(u_lo - 1, 0), v_lo = std::max(v_lo - 1, 0), u_hi = std::min(u_hi + 1, view.width() - 1), v_hi = std::min(v_hi + 1, view.height() - 1);
  if (u_hi < u_lo || v_hi < v_lo) {
    conclude(c, o);
    return c;
  }
  // At most 200 000 rays: a coarser stride over a footprint larger than that.
  const long bins = static_cast<long>(u_hi - u_lo + 1) * static_cast<long>(v_hi - v_lo + 1);
  const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(bins) / 200000.0))));
  // Rays in the model's frame: the scene holds the model where it was built.
  const Transform T_model_view = T_view_model.inverse(Eigen::Isometry);
  const Vec3 origin = T_model_view * view.viewpoint();
  for (int v = v_lo; v <= v_hi; v += stride)
    for (int u = u_lo; u <= u_hi; u += stride) {
      const Vec3 d = view.direction(u, v);
      const RayHit hit = scene_.castRay({origin, T_model_view.linear() * d, 0.0, 1e3}, body_);
      if (hit.hit) judge(c, hit.t, view.at(u, v), o);
    }
  conclude(c, o);
  return c;
}

}  // namespace eigengrasp
