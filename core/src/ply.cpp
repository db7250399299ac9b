#include "eigengrasp/core/ply.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

int PlyElement::property(const std::string& n) const {
  for (std::size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == n) return static_cast<int>(i);
  return -1;
}

const PlyElement* PlyData::element(const std::string& n) const {
  for (const auto& e : elements)
    if (e.name == n) return &e;
  return nullptr;
}

namespace {

[[noreturn]] void bad(const std::string& where, const std::string& why) { throw Error(ErrorCode::ParseError, where, "PLY: " + why); }

bool scalarType(std::string_view t, char& type, int& size) {
  static const struct {
    const char* name;
    char type;
    int size;
  } kTypes[] = {{"char", 'I', 1},   {"int8", 'I', 1},    {"uchar", 'U', 1},  {"uint8", 'U', 1},   {"short", 'I', 2},   {"int16", 'I', 2},
                {"ushort", 'U', 2}, {"uint16", 'U', 2},  {"int", 'I', 4},    {"int32", 'I', 4},   {"uint", 'U', 4},    {"uint32", 'U', 4},
                {"float", 'F', 4},  {"float32", 'F', 4}, {"double", 'F', 8}, {"float64", 'F', 8}};
  for (const auto& k : kTypes)
    if (t == k.name) {
      type = k.type, size = k.size;
      return true;
    }
  return false;
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

}  // namespace

double decodeScalar(const char* p, char type, int size, bool swap) {
  unsigned char b[8];
  std::memcpy(b, p, static_cast<std::size_t>(size));
  if (swap) std::reverse(b, b + size);
  switch (type) {
    case 'F':
      if (size == 4) {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    case 'I':
      if (size == 1) return static_cast<std::int8_t>(b[0]);
      if (size == 2) {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      if (size == 4) {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      } else {
        std::int64_t v;
        std::memcpy(&v, b, 8);
        return static_cast<double>(v);
      }
    default:
      if (size == 1) return b[0];
      if (size == 2) {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      if (size == 4) {
        std::uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      } else {
        std::uint64_t v;
        std::memcpy(&v, b, 8);
        return static_cast<double>(v);
      }
  }
}

namespace {

// A list's length: a whole number, at most what the rest of the data could hold.
std::size_t listLength(double n, std::size_t limit, const std::string& where, const std::string& what) {
  if (!(n >= 0.0) || n != std::floor(n) || n > static_cast<double>(limit)) bad(where, what + ": a list length of " + std::to_string(n) + " that the file cannot hold");
  return static_cast<std::size_t>(n);
}

struct AsciiCursor {
  const char* p;
  const char* end;
  const std::string& where;
  // The next whitespace-separated number ("nan", "inf" and their signs allowed: they are filtered later).
  double next(const std::string& what) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
    if (p >= end) bad(where, "ascii data cut short in " + what);
    const char* tok = p;
    while (p < end && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') ++p;
    const char* s = tok;
    if (*s == '+') ++s;
    double v = 0.0;
    const auto r = std::from_chars(s, p, v);
    if (r.ec == std::errc::result_out_of_range) return std::nan("");  // read as a non-finite value
    if (r.ec != std::errc() || r.ptr != p) bad(where, "ascii data: '" + std::string(tok, static_cast<std::size_t>(std::min<std::ptrdiff_t>(p - tok, 40))) + "' in " + what + " is not a number");
    return v;
  }
  std::size_t left() const { return static_cast<std::size_t>(end - p); }
};

}  // namespace

PlyData readPly(const std::string& bytes, const std::string& where) {
  if (bytes.compare(0, 3, "ply") != 0 || bytes.size() < 4 || (bytes[3] != '\n' && bytes[3] != '\r')) bad(where, "no 'ply' magic line");
  PlyData out;
  bool have_format = false;
  std::size_t pos = 0;
  bool ended = false;
  while (pos < bytes.size()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    const std::string_view line(bytes.data() + pos, eol - pos);
    pos = eol + 1;
    const auto w = words(line);
    if (w.empty()) continue;
    if (w[0] == "ply" || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      ended = true;
      break;
    }
    if (w[0] == "format") {
      if (w.size() != 3) bad(where, "format: expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (w[1] == "ascii") out.format = PlyFormat::Ascii;
      else if (w[1] == "binary_little_endian") out.format = PlyFormat::BinaryLittleEndian;
      else if (w[1] == "binary_big_endian") out.format = PlyFormat::BinaryBigEndian;
      else bad(where, "unknown format '" + std::string(w[1]) + "'");
      have_format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) bad(where, "element: expected 'element <name> <count>'");
      unsigned long long n = 0;
      const auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), n);
      if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size()) bad(where, "element " + std::string(w[1]) + ": '" + std::string(w[2]) + "' is not a count");
      if (n > kMaxPlyRecords) bad(where, "element " + std::string(w[1]) + ": " + std::string(w[2]) + " records, more than the " + std::to_string(kMaxPlyRecords) + " read");
      for (const auto& e : out.elements)
        if (e.name == w[1]) bad(where, "element '" + std::string(w[1]) + "' appears twice");
      out.elements.push_back({std::string(w[1]), static_cast<std::size_t>(n), {}, {}});
    } else if (w[0] == "property") {
      if (out.elements.empty()) bad(where, "a property before any element");
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        if (!scalarType(w[2], p.count_type, p.count_size) || p.count_type == 'F') bad(where, "property list: '" + std::string(w[2]) + "' is not an integer type");
        if (!scalarType(w[3], p.type, p.size)) bad(where, "property list: unknown type '" + std::string(w[3]) + "'");
        p.name = w[4];
      } else if (w.size() == 3) {
        if (!scalarType(w[1], p.type, p.size)) bad(where, "unknown property type '" + std::string(w[1]) + "'");
        p.name = w[2];
      } else {
        bad(where, "property: expected 'property <type> <name>' or 'property list <count type> <type> <name>'");
      }
      if (out.elements.back().property(p.name) >= 0) bad(where, "property '" + p.name + "' appears twice in element '" + out.elements.back().name + "'");
      out.elements.back().properties.push_back(p);
    } else {
      bad(where, "unknown header line '" + std::string(line.substr(0, 60)) + "'");
    }
  }
  if (!ended) bad(where, "the header has no end_header");
  if (!have_format) bad(where, "the header has no format line");
  pos = std::min(pos, bytes.size());
  const std::size_t available = bytes.size() - pos;

  // Each element's smallest possible record against what is left: binary, every scalar's bytes and every
  // list's count; ascii, one character and a separator per value.
  {
    std::size_t left = available + 1;  // ascii: the last value needs no separator
    for (const auto& e : out.elements) {
      std::size_t record = 0;
      for (const auto& p : e.properties) record += out.format == PlyFormat::Ascii ? 2 : static_cast<std::size_t>(p.list ? p.count_size : p.size);
      if (e.count == 0) continue;
      if (record == 0) bad(where, "element '" + e.name + "' has records but no properties");
      if (e.count > left / record)
        bad(where, "element '" + e.name + "' announces " + std::to_string(e.count) + " records; the " + std::to_string(available) + " bytes after the header cannot hold them");
      left -= e.count * record;
    }
  }

  const bool swap = out.format != PlyFormat::Ascii && ((out.format == PlyFormat::BinaryBigEndian) == (std::endian::native == std::endian::little));
  AsciiCursor ascii{bytes.data() + pos, bytes.data() + bytes.size(), where};
  const char* bin = bytes.data() + pos;
  const char* const bin_end = bytes.data() + bytes.size();
  auto need = [&](std::size_t n, const std::string& what) {
    if (static_cast<std::size_t>(bin_end - bin) < n) bad(where, "binary data cut short in " + what);
  };
  for (auto& e : out.elements) {
    e.columns.assign(e.properties.size(), {});
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      e.columns[k].values.reserve(e.properties[k].list ? e.count * 3 : e.count);  // bounded by the check above
      if (e.properties[k].list) e.columns[k].offsets.reserve(e.count + 1), e.columns[k].offsets.push_back(0);
    }
    for (std::size_t r = 0; r < e.count; ++r)
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        PlyColumn& c = e.columns[k];
        const std::string what = e.name + " " + std::to_string(r) + "'s " + p.name;
        if (out.format == PlyFormat::Ascii) {
          if (p.list) {
            const std::size_t n = listLength(ascii.next(what), ascii.left() / 2 + 1, where, what);
            for (std::size_t i = 0; i < n; ++i) c.values.push_back(ascii.next(what));
            c.offsets.push_back(c.values.size());
          } else {
            c.values.push_back(ascii.next(what));
          }
        } else if (p.list) {
          need(static_cast<std::size_t>(p.count_size), what);
          const std::size_t limit = static_cast<std::size_t>(bin_end - bin - p.count_size) / static_cast<std::size_t>(p.size);
          const std::size_t n = listLength(decodeScalar(bin, p.count_type, p.count_size, swap), limit, where, what);
          bin += p.count_size;
          for (std::size_t i = 0; i < n; ++i, bin += p.size) c.values.push_back(decodeScalar(bin, p.type, p.size, swap));
          c.offsets.push_back(c.values.size());
        } else {
          need(static_cast<std::size_t>(p.size), what);
          c.values.push_back(decodeScalar(bin, p.type, p.size, swap));
          bin += p.size;
        }
      }
  }
  return out;
}

}  // namespace eigengrasp
