#include "support/format.hpp"

#include <cstdio>

namespace plantdem::support {

std::string format_number(const char* f, double v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace plantdem::support
