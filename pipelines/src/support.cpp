#include "support.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/renderer.hpp"
#include "eigengrasp/pipelines/pictures.hpp"

namespace eigengrasp {
namespace io {

std::optional<double> finiteNumber(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || text.empty() || !std::isfinite(v)) return std::nullopt;
  return v;
}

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

nlohmann::ordered_json poseJson(const Transform& T) {
  const Eigen::Quaterniond q(T.linear());
  const Vec3 t = T.translation();
  return {{"translation", {t.x(), t.y(), t.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace io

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

}  // namespace eigengrasp
