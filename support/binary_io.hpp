#pragma once
// Raw binary state files: the world's checkpoint, the run's and the pull's checkpoints, the hooks'
// state. Values are copied as their bytes in the machine's own order (a checkpoint is resumed on the
// machine that wrote it); a vector or a string is a u64 count followed by its elements.
//
// Rationale.
// - Doubles are stored as bytes, never printed: the bytes are the state, and a resumed run must continue
//   bit for bit.
// - Both ends keep a 64-bit FNV-1a sum of the bytes they passed, so a format can close with a checksum
//   of everything before it.
// - A short read throws InputError(where, problem(), fix): `problem` is asked at that moment, so the
//   message can name the field that was being read. A stored count larger than the bytes left in the
//   stream is a short read too, and never becomes a huge allocation.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

namespace plantdem::support {

/// 64-bit FNV-1a over a byte stream.
struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t n) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) {
      h ^= p[k];
      h *= 1099511628211ull;
    }
  }
};

class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& out) : out_(out) {}
  /// `n` bytes as they are (none for n == 0).
  void bytes(const void* p, std::size_t n) {
    if (n == 0) return;
    out_.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
    sum_.add(p, n);
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  /// The u64 count of `v`.
  template <class T>
  void count(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
  }
  /// The u64 count, then the elements' bytes.
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    count(v);
    bytes(v.data(), v.size() * sizeof(T));
  }
  /// The u64 length, then the characters.
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    bytes(s.data(), s.size());
  }
  /// FNV-1a of every byte written so far.
  std::uint64_t checksum() const { return sum_.h; }

 private:
  std::ostream& out_;
  Fnv1a sum_;
};

class BinaryReader {
 public:
  /// Reads `in` from its current position; a short read throws InputError(where, problem(), fix).
  BinaryReader(std::istream& in, std::string where, std::function<std::string()> problem, std::string fix);
  /// `n` bytes into `p` (none for n == 0).
  void bytes(void* p, std::size_t n);
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v{};
    bytes(&v, sizeof v);
    return v;
  }
  /// A u64 count, refused as a short read when it exceeds the bytes left (every element takes at
  /// least one), and `v` resized to it.
  template <class T>
  void count(std::vector<T>& v) {
    const auto n = pod<std::uint64_t>();
    if (n > remaining_) short_read();
    v.resize(static_cast<std::size_t>(n));
  }
  template <class T>
  void vec(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    count(v);
    bytes(v.data(), v.size() * sizeof(T));
  }
  /// FNV-1a of every byte read so far.
  std::uint64_t checksum() const { return sum_.h; }

 private:
  [[noreturn]] void short_read() const;

  std::istream& in_;
  std::string where_, fix_;
  std::function<std::string()> problem_;
  std::uint64_t remaining_ = ~std::uint64_t{0};  // the largest u64 when the stream cannot tell
  Fnv1a sum_;
};

}  // namespace plantdem::support
