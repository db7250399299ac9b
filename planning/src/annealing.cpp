#include "eigengrasp/planning/annealing.hpp"

#include <algorithm>
#include <cmath>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

double generatingFunction(double u, double T) {
  const double y = T * (std::pow(1.0 + 1.0 / T, std::abs(u)) - 1.0);
  return u < 0.0 ? -y : y;
}

double generatingFunctionInverse(double y, double T) {
  const double u = std::log1p(std::abs(y) / T) / std::log1p(1.0 / T);
  return y < 0.0 ? -u : u;
}

double generatingFunctionCdf(double y, double T) {
  const double a = std::min(std::abs(y), 1.0);
  const double half = 0.5 * std::log1p(a / T) / std::log1p(1.0 / T);
  return y < 0.0 ? 0.5 - half : 0.5 + half;
}

namespace {

constexpr int kRedraws = 16;        // out-of-range neighbours redrawn at most this often, then clamped
constexpr int kNormalRejections = 64;  // truncated-normal rejection tries before clamping u

// A circular variable's value as the representative nearest the target (the trust region is unwrapped
// about it); others unchanged.
double unwrapped(const SearchVariable& v, double x) {
  if (!v.circular || !v.target.active) return x;
  return v.target.value + std::remainder(x - v.target.value, v.range());
}

// The signed jump, in units of the variable's jump scale, that lands exactly on the target (eq. 7);
// circular variables go the short way round.
double targetJump(const SearchVariable& v, double from) {
  double d = v.target.value - from;
  if (v.circular) d = std::remainder(d, v.range());
  return std::clamp(d / v.jumpScale(), -1.0, 1.0);
}

double drawU(const SearchVariable& v, double from, double T, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  if (!v.target.active) return uniform(rng);
  const double mean = generatingFunctionInverse(targetJump(v, from), T);  // eq. 8
  const double sd = std::sqrt(std::max(0.0, 1.0 - v.target.confidence));  // variance 1 − σ (> 0: sampleNeighbor returns σ = 1's target itself)
  std::normal_distribution<double> normal(mean, sd);
  for (int i = 0; i < kNormalRejections; ++i) {
    const double u = normal(rng);
    if (u >= -1.0 && u <= 1.0) return u;
  }
  return std::clamp(mean, -1.0, 1.0);
}

double wrap(double x, double lo, double hi) {
  const double r = hi - lo;
  x = std::fmod(x - lo, r);
  if (x < 0.0) x += r;
  return lo + x;
}

}  // namespace

double SearchVariable::lower() const {
  if (!confined()) return min;
  return circular ? target.value - target.reach : std::max(min, target.value - target.reach);
}

double SearchVariable::upper() const {
  if (!confined()) return max;
  return circular ? target.value + target.reach : std::min(max, target.value + target.reach);
}

bool SearchVariable::inBounds(double x) const {
  if (circular && !confined()) return true;
  const double u = unwrapped(*this, x);
  const double eps = 1e-12 * range();
  return u >= lower() - eps && u <= upper() + eps;
}

double SearchVariable::held(double x) const {
  if (target.active && target.confidence >= 1.0) return target.value;
  if (!circular) return inBounds(x) ? x : std::clamp(x, lower(), upper());
  const double u = std::clamp(target.value + std::remainder(x - target.value, range()), lower(), upper());
  return min + std::fmod(std::fmod(u - min, range()) + range(), range());
}

double sampleNeighbor(const SearchVariable& v, double T, std::mt19937_64& rng) {
  if (v.fixed) return v.value;
  if (v.target.active && v.target.confidence >= 1.0) return v.target.value;  // σ = 1: onto the target in one step
  const bool wraps = v.circular && !v.confined();
  const double from = unwrapped(v, v.value);
  const double lo = v.lower(), hi = v.upper();
  for (int attempt = 0; attempt < kRedraws; ++attempt) {
    const double y = generatingFunction(drawU(v, from, T, rng), T);
    double next = from + y * v.jumpScale();  // eq. 6
    if (wraps) return wrap(next, v.min, v.max);
    // Snap what rounding pushed a hair outside (a target at the boundary).
    const double eps = 1e-12 * v.range();
    if (next < lo && next > lo - eps) next = lo;
    if (next > hi && next < hi + eps) next = hi;
    if (next >= lo && next <= hi) return v.circular ? wrap(next, v.min, v.max) : next;
  }
  const double last = std::clamp(from + generatingFunction(drawU(v, from, T, rng), T) * v.jumpScale(), lo, hi);
  return v.circular ? wrap(last, v.min, v.max) : last;
}

AnnealingParams AnnealingParams::graspitDefault() { return {7.0, 7.0, 8, 8, 1.0, 1e-6, 1e6, 30000}; }
AnnealingParams AnnealingParams::loop() { return {7.0, 7.0, 8, 8, 1.0, 1e-6, 1e6, 35000}; }
AnnealingParams AnnealingParams::modified() { return {2.38, 2.38, 8, 8, 1e-3, 1e-1, 1e3, 0}; }
AnnealingParams AnnealingParams::strict() { return {0.72, 0.22, 2, 2, 1.0, 1.0, 10, 0}; }
AnnealingParams AnnealingParams::online() { return {0.24, 0.54, 2, 3, 1.0, 1e-2, 10, 100}; }

AnnealingParams AnnealingParams::named(const std::string& set) {
  if (set == "default") return graspitDefault();
  if (set == "loop") return loop();
  if (set == "modified") return modified();
  if (set == "strict") return strict();
  if (set == "online") return online();
  throw Error(ErrorCode::InvalidArgument, "annealing", "unknown parameter set '" + set + "' (default, loop, modified, strict, online)");
}

const std::vector<std::string>& AnnealingParams::parameterNames() {
  static const std::vector<std::string> names{"YC", "HC", "YDIMS", "HDIMS", "NBR_ADJ", "ERR_ADJ", "T0", "K0"};
  return names;
}

void AnnealingParams::set(const std::string& name, double value) {
  requireFinite(value, "annealing", name);
  const bool positive = value > 0.0;
  auto need = [&](bool ok) {
    if (!ok) throw Error(ErrorCode::InvalidArgument, "annealing", name + " = " + std::to_string(value) + " is out of its domain");
  };
  if (name == "YC") need(positive), YC = value;
  else if (name == "HC") need(positive), HC = value;
  else if (name == "YDIMS") need(positive), YDIMS = value;
  else if (name == "HDIMS") need(positive), HDIMS = value;
  else if (name == "NBR_ADJ") need(positive), NBR_ADJ = value;
  else if (name == "ERR_ADJ") need(positive), ERR_ADJ = value;
  else if (name == "T0") need(positive), T0 = value;
  else if (name == "K0") need(value >= 0.0), K0 = value;
  else throw Error(ErrorCode::InvalidArgument, "annealing", "unknown parameter '" + name + "'");
}

double AnnealingParams::cooling(double T0, double c, double k, double d) { return T0 * std::exp(-c * std::pow(k, 1.0 / d)); }

double AnnealingParams::acceptanceProbability(double e_old, double e_new, double k) const {
  if (e_new < e_old) return 1.0;
  return std::exp(ERR_ADJ * (e_old - e_new) / acceptanceTemperature(k));
}

}  // namespace eigengrasp
