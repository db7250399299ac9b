#pragma once
/// \file error.hpp
/// The one exception type the library throws. The CLI prints what() on one line and exits with 2.
#include <stdexcept>
#include <string>

namespace eigengrasp {

/// What kind of problem an Error reports; lets callers react without parsing messages.
enum class ErrorCode {
  FileNotFound,     ///< a path that does not exist or cannot be read
  ParseError,       ///< a file that exists but is malformed
  InvalidArgument,  ///< a value out of range, NaN, wrong size, unknown name
  Unsupported,      ///< valid input the library does not handle (e.g. a ball joint)
  Internal          ///< a library failure (Embree device, Assimp exporter, ...)
};

const char* toString(ErrorCode code);

/// An error with a precise, one-line message: "<where>: <problem>".
class Error : public std::runtime_error {
public:
  Error(ErrorCode code, const std::string& where, const std::string& problem);
  ErrorCode code() const { return code_; }

private:
  ErrorCode code_;
};

/// Throws InvalidArgument if value is not finite; `what` names the quantity.
void requireFinite(double value, const std::string& where, const std::string& what);

}  // namespace eigengrasp
