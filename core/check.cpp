#include "core/check.h"

#include <cstdio>
#include <cstdlib>

namespace rassl::internal {

void CheckFailed(const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "rassl: %s:%d: %s\n", file, line, message.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace rassl::internal
