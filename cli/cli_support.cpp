#include "cli_support.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "eigengrasp/core/error.hpp"


namespace eigengrasp::cli {






Transform cameraPoseFrom(const std::vector<double>& v) {
  if (v.size() != 7) throw Error(ErrorCode::InvalidArgument, "--camera-pose", "expected x,y,z,qw,qx,qy,qz (7 numbers)");
  for (double x : v) requireFinite(x, "--camera-pose", "a value");
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (q.norm() < 1e-9) throw Error(ErrorCode::InvalidArgument, "--camera-pose", "zero quaternion");
  return makeTransform(Vec3(v[0], v[1], v[2]), q.normalized().toRotationMatrix());
}

void addWorldPoses(nlohmann::ordered_json& out, const std::vector<double>& pose) {
  if (pose.empty()) return;
  const Transform T_world_camera = cameraPoseFrom(pose);
  out["T_world_camera"] = poseJson(T_world_camera);
  for (auto& o : out["objects"]) {
    const auto& p = o["T_camera_object"];
    const auto& t = p["translation"];
    const auto& q = p["quaternion_wxyz"];
    const Transform T = makeTransform(Vec3(t[0].get<double>(), t[1].get<double>(), t[2].get<double>()),
                                      Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>()).toRotationMatrix());
    o["T_world_object"] = poseJson(T_world_camera * T);
  }
}

void writeJsonFile(const nlohmann::ordered_json& j, const std::string& path) {
  if (path.empty()) return;
  std::ofstream f(path);
  if (!f) throw Error(ErrorCode::InvalidArgument, path, "cannot write");
  f << j.dump(2) << "\n";
  std::printf("wrote %s\n", path.c_str());
}



double parseNumber(const std::string& text, const std::string& what) {
  const std::optional<double> v = finiteNumber(text);
  if (!v) throw Error(ErrorCode::InvalidArgument, what, "'" + text + "' is not a finite number");
  return *v;
}

// "1s", "250ms", "2.5" (seconds).
double parseBudget(std::string text) {
  double scale = 1.0;
  if (text.size() > 2 && text.substr(text.size() - 2) == "ms") scale = 1e-3, text.resize(text.size() - 2);
  else if (!text.empty() && text.back() == 's') text.pop_back();
  const double seconds = parseNumber(text, "--budget") * scale;
  if (seconds <= 0.0 || seconds > 86400.0) throw Error(ErrorCode::InvalidArgument, "--budget", "must be in (0, 86400] s");
  return seconds;
}

}  // namespace eigengrasp::cli
