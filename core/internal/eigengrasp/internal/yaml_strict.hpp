#pragma once
/// \file yaml_strict.hpp
/// Strict YAML reading shared by every reader of the project's YAML files (hand, arm, tag registry, reach
/// and run scenes, eval datasets, postures). Internal: not installed, and no public header includes it.
/// An unknown key is an error that names the key, the file and the keys allowed there, so a misspelled
/// `plan_time` never falls back to a default in silence. Every conversion names the file and the key.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/transform.hpp"

namespace eigengrasp::internal {

/// Runs a reader's body: a yaml-cpp exception it did not check for itself (an operator[] on a scalar, a
/// conversion) still becomes an Error naming the file and the line, never an escaping YAML::Exception.
template <class F>
auto guarded(const std::filesystem::path& path, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::ParseError, path.string(), "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

/// Levenshtein distance, for "did you mean" on a misspelled key.
inline std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// `path` + "." + `key`, or `key` at the root.
inline std::string keyPath(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

/// Throws ParseError unless `node` is a map (or absent) whose every key is in `allowed`:
/// "<file>: <path>.<key>: unknown key (did you mean 'x'? allowed here: a, b, c)".
inline void requireKnownKeys(const YAML::Node& node, const std::string& file, const std::string& path, std::initializer_list<std::string_view> allowed) {
  if (!node) return;
  if (!node.IsMap()) throw Error(ErrorCode::ParseError, file, (path.empty() ? std::string("(root)") : path) + ": expected a map");
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) throw Error(ErrorCode::ParseError, file, (path.empty() ? std::string("(root)") : path) + ": a key is not a plain string");
    const std::string key = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list, nearest;
    std::size_t best = std::numeric_limits<std::size_t>::max();
    for (std::string_view a : allowed) {
      list += (list.empty() ? "" : ", ") + std::string(a);
      const std::size_t d = editDistance(key, a);
      if (d < best) best = d, nearest = a;
    }
    const std::string hint = best <= std::max<std::size_t>(2, key.size() / 3) ? "did you mean '" + nearest + "'? " : "";
    throw Error(ErrorCode::ParseError, file, keyPath(path, key) + ": unknown key (" + hint + "allowed here: " + list + ")");
  }
}

/// Loads a YAML file: FileNotFound when it is not a file, ParseError with the line when it is malformed.
inline YAML::Node loadYaml(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(ErrorCode::FileNotFound, path.string(), "no such " + what + " file");
  try {
    return YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::ParseError, path.string(), "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

/// A finite number at `key`: "expected a number" / "not finite" otherwise.
inline double number(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n || !n.IsScalar()) throw Error(ErrorCode::ParseError, file, key + ": expected a number");
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) throw Error(ErrorCode::ParseError, file, key + ": '" + n.Scalar() + "' is not a number");
  if (!std::isfinite(v)) throw Error(ErrorCode::ParseError, file, key + ": " + n.Scalar() + " is not finite");
  return v;
}

/// A number in [lo, hi] at `key`, with the unit in the message.
inline double numberIn(const YAML::Node& n, const std::string& file, const std::string& key, double lo, double hi, const std::string& unit = "") {
  const double v = number(n, file, key);
  if (v < lo || v > hi)
    throw Error(ErrorCode::ParseError, file, key + ": " + n.Scalar() + " is outside [" + YAML::Node(lo).Scalar() + ", " + YAML::Node(hi).Scalar() + "]" + (unit.empty() ? "" : " " + unit));
  return v;
}

/// An integer in [lo, hi] at `key`.
inline long integerIn(const YAML::Node& n, const std::string& file, const std::string& key, long lo, long hi) {
  if (!n || !n.IsScalar()) throw Error(ErrorCode::ParseError, file, key + ": expected an integer");
  long long v = 0;
  if (!YAML::convert<long long>::decode(n, v)) throw Error(ErrorCode::ParseError, file, key + ": '" + n.Scalar() + "' is not an integer");
  if (v < lo || v > hi) throw Error(ErrorCode::ParseError, file, key + ": " + n.Scalar() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<long>(v);
}

/// true or false at `key`.
inline bool boolean(const YAML::Node& n, const std::string& file, const std::string& key) {
  bool v = false;
  if (!n || !n.IsScalar() || !YAML::convert<bool>::decode(n, v)) throw Error(ErrorCode::ParseError, file, key + ": expected true or false");
  return v;
}

/// A non-empty string at `key`.
inline std::string text(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n || !n.IsScalar() || n.Scalar().empty()) throw Error(ErrorCode::ParseError, file, key + ": expected a string");
  return n.Scalar();
}

/// Exactly `count` finite numbers at `key`.
inline std::vector<double> numbers(const YAML::Node& n, std::size_t count, const std::string& file, const std::string& key) {
  if (!n || !n.IsSequence() || n.size() != count) throw Error(ErrorCode::ParseError, file, key + ": expected " + std::to_string(count) + " numbers");
  std::vector<double> v;
  for (std::size_t i = 0; i < count; ++i) v.push_back(number(n[i], file, key + "[" + std::to_string(i) + "]"));
  return v;
}

/// A rotation's quaternion (w, x, y, z) must have a norm near 1: a typo (a missing digit, a sign) must not
/// be normalised into some other rotation, and components like 1e300 must not overflow into the identity.
inline void requireUnitQuaternion(const std::vector<double>& q, const std::string& file, const std::string& key) {
  for (double c : q)
    if (!(std::abs(c) <= 1.0 + 1e-3)) throw Error(ErrorCode::ParseError, file, key + ": a component is outside [-1, 1] (a unit quaternion w, x, y, z)");
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(n - 1.0) > 1e-2) throw Error(ErrorCode::ParseError, file, key + ": its norm is " + std::to_string(n) + ", not 1 (a unit quaternion w, x, y, z)");
}

/// A pose {translation: [x, y, z], rpy: [r, p, y]} or {translation, quaternion_wxyz: [w, x, y, z]} (m, rad);
/// the identity when absent, zero for a missing part. Used by every reader of a pose.
inline Transform pose(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n) return Transform::Identity();
  if (!n.IsMap()) throw Error(ErrorCode::ParseError, file, key + ": expected {translation, rpy} or {translation, quaternion_wxyz}");
  requireKnownKeys(n, file, key, {"translation", "rpy", "quaternion_wxyz"});
  if (n["rpy"] && n["quaternion_wxyz"]) throw Error(ErrorCode::ParseError, file, key + ": give rpy or quaternion_wxyz, not both");
  const std::vector<double> t = n["translation"] ? numbers(n["translation"], 3, file, key + ".translation") : std::vector<double>{0, 0, 0};
  Mat3 R = Mat3::Identity();
  if (n["quaternion_wxyz"]) {
    const std::vector<double> q = numbers(n["quaternion_wxyz"], 4, file, key + ".quaternion_wxyz");
    requireUnitQuaternion(q, file, key + ".quaternion_wxyz");
    R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  } else if (n["rpy"]) {
    const std::vector<double> r = numbers(n["rpy"], 3, file, key + ".rpy");
    R = rotationFromRpy(r[0], r[1], r[2]);
  }
  return makeTransform(Vec3(t[0], t[1], t[2]), R);
}

}  // namespace eigengrasp::internal
