// Raw binary reading; see binary_io.hpp for the format and the error contract.
#include "support/binary_io.hpp"

#include <algorithm>

#include "support/error.hpp"

namespace plantdem::support {

BinaryReader::BinaryReader(std::istream& in, std::string where, std::function<std::string()> problem,
                           std::string fix)
    : in_(in), where_(std::move(where)), fix_(std::move(fix)), problem_(std::move(problem)) {
  const auto here = in_.tellg();
  if (here != std::istream::pos_type(-1) && in_.seekg(0, std::ios::end)) {
    const auto end = in_.tellg();
    in_.seekg(here);
    if (end != std::istream::pos_type(-1)) remaining_ = static_cast<std::uint64_t>(end - here);
  }
  in_.clear();
}

void BinaryReader::bytes(void* p, std::size_t n) {
  if (n == 0) return;
  in_.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
  if (static_cast<std::size_t>(in_.gcount()) != n) short_read();
  remaining_ -= std::min<std::uint64_t>(remaining_, n);
  sum_.add(p, n);
}

void BinaryReader::short_read() const { throw InputError(where_, problem_(), fix_); }

}  // namespace plantdem::support
