#include "deltacast/peak_memory.h"

#include <sys/resource.h>

namespace deltacast {

std::uint64_t peak_rss_bytes() {
  rusage usage{};
  if (::getrusage(RUSAGE_SELF, &usage) != 0 || usage.ru_maxrss < 0) return 0;
  // Linux reports kibibytes (macOS bytes; the project builds on Linux).
  return static_cast<std::uint64_t>(usage.ru_maxrss) * 1024u;
}

}  // namespace deltacast
