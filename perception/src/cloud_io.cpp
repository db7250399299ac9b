// Point-cloud files without PCL's io library (which brings VTK and 60 more libraries into every process):
// PCD (ascii, binary, binary_compressed) and PLY (ascii, binary little or big endian). Tested against
// pcl::io on every PCD in the shared data.
#include <algorithm>
#include <bit>  // std::endian
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/ply.hpp"
#include "eigengrasp/perception/point_cloud.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {

// The most points a cloud file may announce (a Kinect frame has 307 200; a 16-megapixel depth image 16.7 M).
constexpr double kMaxCloudPoints = 50e6;

[[noreturn]] void bad(const fs::path& path, const std::string& why) { throw Error(ErrorCode::ParseError, path.string(), why); }

std::string readAll(const fs::path& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw Error(ErrorCode::FileNotFound, path.string(), "cannot open");
  const std::streamoff size = f.tellg();
  if (size < 0) throw Error(ErrorCode::FileNotFound, path.string(), "cannot read");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  f.seekg(0);
  if (!f.read(bytes.data(), size)) throw Error(ErrorCode::FileNotFound, path.string(), "cannot read");
  return bytes;
}

// One scalar field of a record: its byte offset, size and type ('F' float, 'I' signed, 'U' unsigned).
struct Field {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  std::size_t offset = 0;  // in a point-major record
};

double decode(const char* p, const Field& f, bool swap) {
  if (f.type == 'F' && f.size == 4 && !swap) {  // nearly every cloud's x, y, z: a fixed-size copy, inlined
    float v;
    std::memcpy(&v, p, 4);
    return v;
  }
  return decodeScalar(p, f.type, f.size, swap);
}

// liblzf's format (what PCL's binary_compressed uses): a control byte < 32 starts a run of ctrl + 1
// literals; otherwise a back reference of length (ctrl >> 5) + 2 (7: plus the next byte) at distance
// ((ctrl & 31) << 8) + next byte + 1.
bool lzfDecompress(const unsigned char* in, std::size_t n_in, unsigned char* out, std::size_t n_out) {
  std::size_t i = 0, o = 0;
  while (i < n_in) {
    const unsigned ctrl = in[i++];
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (i + len > n_in || o + len > n_out) return false;
      for (std::size_t k = 0; k < len; ++k) out[o + k] = in[i + k];  // runs of ≤ 32 bytes: a loop beats a call
      i += len, o += len;
    } else {
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (i >= n_in) return false;
        len += in[i++];
      }
      if (i >= n_in) return false;
      const std::size_t back = ((ctrl & 31u) << 8) + in[i++] + 1;
      len += 2;
      if (back > o || o + len > n_out) return false;
      for (std::size_t k = 0; k < len; ++k, ++o) out[o] = out[o - back];  // short, and may overlap: byte by byte
    }
  }
  return o == n_out;
}

// Fills the cloud from values got per point by `value(point, field, element)`.
template <class Value>
void collect(const std::vector<Field>& fields, std::size_t points, Value&& value, PointCloud& out, const fs::path& path) {
  int fx = -1, fy = -1, fz = -1, fl = -1;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string& n = fields[i].name;
    if (n == "x") fx = static_cast<int>(i);
    if (n == "y") fy = static_cast<int>(i);
    if (n == "z") fz = static_cast<int>(i);
    if (n == "label") fl = static_cast<int>(i);
  }
  if (fx < 0 || fy < 0 || fz < 0) bad(path, "the cloud has no x, y, z fields");
  out.points.reserve(points);
  for (std::size_t p = 0; p < points; ++p) {
    const Vec3 v(value(p, fx), value(p, fy), value(p, fz));
    if (!v.allFinite()) continue;
    out.points.push_back(v);
    if (fl >= 0) {
      const double l = value(p, fl);
      if (!(std::abs(l) <= 2147483647.0)) bad(path, "point " + std::to_string(p) + ": label " + std::to_string(l) + " is not a 32-bit integer");
      out.labels.push_back(static_cast<int>(l));
    }
  }
}

PointCloud readPcd(const fs::path& path, const std::string& bytes) {
  std::vector<Field> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  long width = -1, height = 1, points = -1;
  std::string data;
  Vec3 viewpoint = Vec3::Zero();
  std::size_t pos = 0;
  while (pos < bytes.size() && data.empty()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    std::istringstream line(bytes.substr(pos, eol - pos));
    pos = eol + 1;
    std::string key;
    if (!(line >> key) || key[0] == '#') continue;
    std::vector<std::string> v;
    for (std::string w; line >> w;) v.push_back(w);
    auto number = [&](const std::string& s) {
      double x = 0.0;
      const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(x)) bad(path, "PCD header: '" + s + "' in " + key + " is not a number");
      return x;
    };
    // A whole number in [0, hi], checked before it is cast (a POINTS of 1e30 must not overflow a long).
    auto whole = [&](const std::string& s, double hi) {
      const double x = number(s);
      if (x < 0 || x > hi || x != std::floor(x)) bad(path, "PCD header: " + key + " " + s + " is not a whole number in [0, " + std::to_string(static_cast<long long>(hi)) + "]");
      return static_cast<long>(x);
    };
    if (key == "FIELDS") {
      for (const auto& n : v) fields.push_back({n});
    } else if (key == "SIZE") {
      for (const auto& s : v) sizes.push_back(static_cast<int>(whole(s, 8)));
    } else if (key == "TYPE") {
      for (const auto& s : v) types.push_back(s.empty() ? '?' : s[0]);
    } else if (key == "COUNT") {
      for (const auto& s : v) counts.push_back(static_cast<int>(whole(s, 100000)));
    } else if (key == "WIDTH" && !v.empty()) {
      width = whole(v[0], kMaxCloudPoints);
    } else if (key == "HEIGHT" && !v.empty()) {
      height = whole(v[0], kMaxCloudPoints);
    } else if (key == "POINTS" && !v.empty()) {
      points = whole(v[0], kMaxCloudPoints);
    } else if (key == "VIEWPOINT" && v.size() >= 3) {
      viewpoint = Vec3(number(v[0]), number(v[1]), number(v[2]));
    } else if (key == "DATA") {
      data = v.empty() ? "?" : v[0];
    }
  }
  const std::pair<const char*, bool> required[] = {{"FIELDS", !fields.empty()}, {"SIZE", !sizes.empty()}, {"TYPE", !types.empty()},
                                                   {"WIDTH", width >= 0}, {"DATA", !data.empty()}};
  for (const auto& [key, present] : required)
    if (!present) bad(path, std::string("not a PCD file (no ") + key + " in the header)");
  if (static_cast<double>(width) * static_cast<double>(height) > kMaxCloudPoints) bad(path, "PCD header: WIDTH × HEIGHT is over the " + std::to_string(static_cast<long>(kMaxCloudPoints)) + " points read");
  if (points < 0) points = width * height;
  if (sizes.size() != fields.size() || types.size() != fields.size() || (!counts.empty() && counts.size() != fields.size()))
    bad(path, "PCD header: FIELDS, SIZE, TYPE and COUNT do not match");
  if (points <= 0) bad(path, "the cloud is empty (POINTS " + std::to_string(points) + ")");
  std::size_t record = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    Field& f = fields[i];
    f.size = sizes[i], f.type = types[i], f.count = counts.empty() ? 1 : counts[i];
    const bool ok = (f.type == 'F' && (f.size == 4 || f.size == 8)) || ((f.type == 'I' || f.type == 'U') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8));
    if (!ok || f.count < 1) bad(path, "PCD header: field '" + f.name + "' has TYPE " + f.type + " SIZE " + std::to_string(f.size) + " COUNT " + std::to_string(f.count));
    f.offset = record;
    record += static_cast<std::size_t>(f.size) * static_cast<std::size_t>(f.count);
  }
  const std::size_t n = static_cast<std::size_t>(points);
  const std::size_t left = bytes.size() - std::min(pos, bytes.size());
  PointCloud out;
  out.viewpoint = viewpoint;
  if (data == "ascii") {
    // Each line: every field's COUNT values; the first value of a field is the one kept.
    std::vector<std::size_t> first(fields.size());
    std::size_t column = 0;
    for (std::size_t i = 0; i < fields.size(); ++i) first[i] = column, column += static_cast<std::size_t>(fields[i].count);
    if (n > (left + 1) / (2 * column)) bad(path, "PCD ascii data: POINTS " + std::to_string(n) + " that the " + std::to_string(left) + " bytes after the header cannot hold");
    std::vector<double> values;
    values.reserve(n * column);
    const char* p = bytes.data() + std::min(pos, bytes.size());
    const char* const end = bytes.data() + bytes.size();
    std::size_t rows = 0;
    while (p < end && rows < n) {
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (!eol) eol = end;
      std::size_t got = 0;
      for (const char* q = p; got < column;) {
        while (q < eol && (*q == ' ' || *q == '\t' || *q == '\r')) ++q;
        if (q >= eol) break;
        double x = 0.0;
        const char* tok = q;
        while (q < eol && *q != ' ' && *q != '\t' && *q != '\r') ++q;
        const std::string_view t(tok, static_cast<std::size_t>(q - tok));
        if (t == "nan" || t == "NaN" || t == "-nan") x = std::nan("");
        else if (std::from_chars(tok, q, x).ec != std::errc()) bad(path, "PCD ascii data: '" + std::string(t) + "' is not a number (row " + std::to_string(rows + 1) + ")");
        values.push_back(x);
        ++got;
      }
      if (got > 0) {
        if (got != column) bad(path, "PCD ascii data: row " + std::to_string(rows + 1) + " has " + std::to_string(got) + " values, the header " + std::to_string(column));
        ++rows;
      }
      p = eol + 1;
    }
    if (rows < n) bad(path, "PCD ascii data: " + std::to_string(rows) + " rows for POINTS " + std::to_string(n));
    collect(fields, n, [&](std::size_t pt, int f) { return values[pt * column + first[static_cast<std::size_t>(f)]]; }, out, path);
  } else if (data == "binary") {
    if (n > left / record) bad(path, "PCD binary data: POINTS " + std::to_string(n) + " need " + std::to_string(n) + " × " + std::to_string(record) + " bytes, the file has " + std::to_string(left) + " after the header");
    const char* base = bytes.data() + pos;
    collect(fields, n, [&](std::size_t pt, int f) { return decode(base + pt * record + fields[static_cast<std::size_t>(f)].offset, fields[static_cast<std::size_t>(f)], false); }, out, path);
  } else if (data == "binary_compressed") {
    if (bytes.size() < pos + 8) bad(path, "PCD binary_compressed data: no sizes");
    std::uint32_t packed = 0, unpacked = 0;
    std::memcpy(&packed, bytes.data() + pos, 4);
    std::memcpy(&unpacked, bytes.data() + pos + 4, 4);
    if (bytes.size() < pos + 8 + packed || n > std::numeric_limits<std::uint32_t>::max() / record || unpacked != n * record)
      bad(path, "PCD binary_compressed data: the sizes do not match the header");
    if (unpacked > 100ull * packed + 64) bad(path, "PCD binary_compressed data: " + std::to_string(packed) + " bytes cannot unpack to " + std::to_string(unpacked));  // LZF expands at most ~88×
    std::vector<unsigned char> raw(unpacked);
    if (!lzfDecompress(reinterpret_cast<const unsigned char*>(bytes.data() + pos + 8), packed, raw.data(), raw.size()))
      bad(path, "PCD binary_compressed data: corrupt LZF stream");
    // Field-major: all points' values of the first field, then of the second, …
    std::vector<std::size_t> start(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) start[i] = fields[i].offset * n;
    collect(fields, n, [&](std::size_t pt, int f) {
      const Field& fd = fields[static_cast<std::size_t>(f)];
      return decode(reinterpret_cast<const char*>(raw.data()) + start[static_cast<std::size_t>(f)] + pt * static_cast<std::size_t>(fd.size) * static_cast<std::size_t>(fd.count), fd, false);
    }, out, path);
  } else {
    bad(path, "PCD header: unknown DATA '" + data + "'");
  }
  return out;
}

PointCloud readPlyCloud(const fs::path& path, const std::string& bytes) {
  const PlyData ply = readPly(bytes, path.string());
  const PlyElement* v = ply.element("vertex");
  if (!v || v->count == 0) bad(path, "the PLY file has no vertices");
  std::vector<Field> fields;
  for (const auto& p : v->properties) {
    if (p.list) bad(path, "PLY: a list property in the vertex element is not read here");
    fields.push_back({p.name, p.size, p.type, 1, 0});
  }
  PointCloud out;
  collect(fields, v->count, [&](std::size_t pt, int f) { return v->columns[static_cast<std::size_t>(f)].values[pt]; }, out, path);
  return out;
}

}  // namespace

PointCloud loadPointCloud(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorCode::FileNotFound, path.string(), "no such point cloud");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".pcd" && ext != ".ply") throw Error(ErrorCode::ParseError, path.string(), "not a point cloud format read here (PCD, PLY)");
  const std::string bytes = readAll(path);
  PointCloud out = ext == ".pcd" ? readPcd(path, bytes) : readPlyCloud(path, bytes);
  if (out.points.empty()) throw Error(ErrorCode::ParseError, path.string(), "the cloud has no finite point (empty, or all NaN)");
  return out;
}

void savePointCloudPcd(const PointCloud& cloud, const fs::path& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write");
  const Vec3& v = cloud.viewpoint;
  f << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << cloud.points.size()
    << "\nHEIGHT 1\nVIEWPOINT " << v.x() << " " << v.y() << " " << v.z() << " 1 0 0 0\nPOINTS " << cloud.points.size() << "\nDATA binary\n";
  for (const Vec3& p : cloud.points) {
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
    f.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
  }
  if (!f) throw Error(ErrorCode::InvalidArgument, path.string(), "cannot write");
}

}  // namespace eigengrasp
