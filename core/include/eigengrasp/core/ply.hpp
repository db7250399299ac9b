#pragma once
/// \file ply.hpp
/// A strict reader of PLY files (ascii, binary little- or big-endian): every element with every property,
/// as numbers. The mesh reader (vertex x, y, z and face vertex_indices) and the point-cloud reader (vertex
/// x, y, z[, label]) both read through it. Before anything is allocated, each element's count is checked
/// against what the rest of the file can hold, so a header announcing 10 million vertices over a few bytes
/// is an error at once, not a hang or an allocation of gigabytes.
#include <cstddef>
#include <string>
#include <vector>

namespace eigengrasp {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  char type = 'F';        ///< 'F' floating point, 'I' signed integer, 'U' unsigned integer
  int size = 4;           ///< bytes: 1, 2, 4 or 8
  bool list = false;      ///< a list property: a count (count_type, count_size), then that many values
  char count_type = 'U';
  int count_size = 1;
};

/// One property's values over an element's records. A scalar property has one value per record and no
/// offsets; a list property has offsets (records + 1) into `values`.
struct PlyColumn {
  std::vector<double> values;
  std::vector<std::size_t> offsets;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
  std::vector<PlyColumn> columns;  ///< one per property, filled by readPly

  /// The index of a property by name, or −1.
  int property(const std::string& name) const;
};

struct PlyData {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;

  /// The element by name, or nullptr.
  const PlyElement* element(const std::string& name) const;
};

/// One binary scalar as a double: type 'F', 'I' or 'U' of 1, 2, 4 or 8 bytes (PLY's and PCD's types),
/// byte-swapped first when `swap`. `bytes` must hold `size` bytes.
double decodeScalar(const char* bytes, char type, int size, bool swap);

/// The most records one element may announce (a further bound comes from the file's size).
constexpr std::size_t kMaxPlyRecords = 200'000'000;

/// Parses a whole PLY file held in `bytes`. `where` names it in errors. Throws Error(ParseError) for a
/// missing magic or end_header, an unknown format, type or header line, a count the file cannot hold, a
/// non-number in ascii data, or data cut short.
PlyData readPly(const std::string& bytes, const std::string& where);

}  // namespace eigengrasp
