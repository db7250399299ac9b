#include "cli_support.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "eigengrasp/core/error.hpp"

#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/renderer.hpp"

namespace eigengrasp::cli {

void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  if (!f) throw Error(ErrorCode::InvalidArgument, p.string(), "cannot write");
  f << text;
}

void runGnuplot(const std::filesystem::path& script) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0)
    throw Error(ErrorCode::Internal, "gnuplot", "not found: install gnuplot-nox (scripts/setup.sh does) to draw " + script.string());
  // gnuplot's own first complaint, on one line, when the script fails (bad data, a bad value in it).
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw Error(ErrorCode::Internal, "gnuplot", "could not start it");
  std::string said;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p))
    if (said.size() < 400) said += buf;
  if (::pclose(p) != 0) {
    for (char& c : said)
      if (c == '\n' || c == '\r') c = ' ';
    throw Error(ErrorCode::InvalidArgument, script.string(), "gnuplot could not draw it: " + said.substr(0, 300));
  }
}

void Progress::tick(const std::string& what) {
  ++done;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double eta = done > 0 ? el / done * (total - done) : 0.0;
  std::fprintf(stderr, "\r[%d/%d] %-40s %5.0f s elapsed, ETA %4.0f s ", done, total, what.c_str(), el, eta);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}


nlohmann::json vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }
nlohmann::json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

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

nlohmann::ordered_json poseJson(const Transform& T) {
  const Eigen::Quaterniond q(T.linear());
  const Vec3 t = T.translation();
  return {{"translation", {t.x(), t.y(), t.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

void renderGrasp(const HandModel& hand, const HandState& state, std::shared_ptr<const Mesh> object,
                 const std::vector<GraspContact>& contacts, const std::string& path, int tile_size) {
  HandScene picture = HandScene::build(hand, std::move(object), Transform::Identity(), true);
  // Contacts as red dots, 4 mm across, so a person sees where the hand touches.
  const auto dot = std::make_shared<const Mesh>(makeSphere(0.002, 8, 12));
  for (const auto& c : contacts)
    picture.scene.setColor(picture.scene.addBody(dot, makeTransform(c.point, Mat3::Identity()), "contact"), Vec3(0.9, 0.1, 0.1));
  picture.update(state);
  savePng(renderViews(picture.scene, standardViews(picture.scene.bounds(), tile_size)), path);
}

double parseNumber(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw Error(ErrorCode::InvalidArgument, what, "'" + text + "' is not a number");
  requireFinite(v, what, "'" + text + "'");
  return v;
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
