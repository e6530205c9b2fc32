#pragma once
// Raw binary state of the hooks in the pull's checkpoint (native byte order, as World::save_state: a
// checkpoint is resumed on the machine that wrote it). A vector is a u64 length and its elements.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "solver/error.hpp"

namespace plantdem::pull::hook_io {

template <class T>
void put(std::ostream& o, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  o.write(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
void get(std::istream& in, T& v, const std::string& where) {
  static_assert(std::is_trivially_copyable_v<T>);
  in.read(reinterpret_cast<char*>(&v), sizeof v);
  if (!in) throw InputError(where, "is truncated (effect state)", "rerun without --resume");
}

template <class T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  put(o, static_cast<std::uint64_t>(v.size()));
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}

/// Reads a vector that must have `expected` elements (the size the rebuilt pull gives it), or any size
/// when `expected` is negative.
template <class T>
void get_vec(std::istream& in, std::vector<T>& v, const std::string& where, long long expected = -1) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::uint64_t n = 0;
  get(in, n, where);
  if (n > (std::uint64_t{1} << 32) || (expected >= 0 && n != static_cast<std::uint64_t>(expected)))
    throw InputError(where, "has effect state of another pull (" + std::to_string(n) + " entries, expected " +
                     std::to_string(expected) + ")", "resume with the plant, options and bed that wrote it");
  v.resize(static_cast<size_t>(n));
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw InputError(where, "is truncated (effect state)", "rerun without --resume");
}

}  // namespace plantdem::pull::hook_io
