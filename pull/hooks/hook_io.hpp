#pragma once
// The hooks' state in the pull's checkpoint, read and written with support::BinaryReader and
// BinaryWriter (native byte order, as World::save_state: a checkpoint is resumed on the machine that
// wrote it). A vector is a u64 length and its elements.
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

#include "solver/error.hpp"
#include "support/binary_io.hpp"

namespace plantdem::pull::hook_io {

/// Reads the hooks' state from `in`'s position; a short read is a truncated effect state.
inline support::BinaryReader reader(std::istream& in, const std::string& where) {
  return support::BinaryReader(
      in, where, [] { return std::string("is truncated (effect state)"); }, "rerun without --resume");
}

/// Reads a vector that must have `expected` elements (the size the rebuilt pull gives it), or any size
/// when `expected` is negative. A wrong count is another pull's state, not a short read, so it is
/// checked before the elements are read.
template <class T>
void get_vec(support::BinaryReader& in, std::vector<T>& v, const std::string& where,
             long long expected = -1) {
  const auto n = in.pod<std::uint64_t>();
  if (n > (std::uint64_t{1} << 32) || (expected >= 0 && n != static_cast<std::uint64_t>(expected)))
    throw InputError(where, "has effect state of another pull (" + std::to_string(n) + " entries, expected " +
                     std::to_string(expected) + ")", "resume with the plant, options and bed that wrote it");
  v.resize(static_cast<size_t>(n));
  in.bytes(v.data(), v.size() * sizeof(T));
}

}  // namespace plantdem::pull::hook_io
