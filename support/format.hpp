#pragma once
// Numbers as text, one way for the whole project: messages, CSV and JSON fields, cache keys.
//
// Rationale.
// - Every message that names a value ("radius 0.0042 m is below ...") and every text file that stores
//   one goes through printf-style conversion, so the digits a user sees are the same everywhere and a
//   value written with `exact()` reads back to the same double.
// - The printf form is kept (not iostreams) because a format such as "%.4g" or "%.3f" is what callers
//   mean, and it does not depend on a stream's locale or sticky flags.
#include <cstdint>
#include <string>

namespace plantdem::support {

/// `v` through one printf conversion `f` taking a double ("%.6g", "%.3f", "%.9e"). `f` must hold
/// exactly one such conversion; the result is cut at 127 characters.
std::string format_number(const char* f, double v);

/// Six significant digits ("%.6g"): the default for a value quoted in a message.
inline std::string num(double v) { return format_number("%.6g", v); }

/// Sixteen hex digits, zero-padded ("00ab..."): hashes and keys in file names and JSON.
std::string hex64(std::uint64_t v);

/// Seventeen significant digits ("%.17g"): a double that reads back bit for bit (files, cache keys).
inline std::string exact(double v) { return format_number("%.17g", v); }

}  // namespace plantdem::support
