// The process's peak resident set size, for the per-rank memory figures of the report.
#pragma once

#include <cstdint>

namespace deltacast {

// Peak RSS of this process so far in bytes (getrusage ru_maxrss); 0 where it is not available.
std::uint64_t peak_rss_bytes();

}  // namespace deltacast
