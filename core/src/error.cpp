#include "eigengrasp/core/error.hpp"

#include <cmath>

namespace eigengrasp {

const char* toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::FileNotFound: return "file not found";
    case ErrorCode::ParseError: return "parse error";
    case ErrorCode::InvalidArgument: return "invalid argument";
    case ErrorCode::Unsupported: return "unsupported";
    case ErrorCode::Internal: return "internal error";
  }
  return "unknown error";
}

Error::Error(ErrorCode code, const std::string& where, const std::string& problem)
    : std::runtime_error(where.empty() ? problem : where + ": " + problem), code_(code) {}

void requireFinite(double value, const std::string& where, const std::string& what) {
  if (!std::isfinite(value)) {
    throw Error(ErrorCode::InvalidArgument, where, what + " is not finite (" + std::to_string(value) + ")");
  }
}

}  // namespace eigengrasp
