// A closed range of scalar values.
#pragma once

#include <algorithm>
#include <limits>

namespace deltacast {

// [min, max]; empty() until a value was included. Merge per-box ranges (min of mins, max of
// maxes) to get a volume's range, e.g. by an allreduce.
struct ValueRange {
  float min = std::numeric_limits<float>::infinity();
  float max = -std::numeric_limits<float>::infinity();

  bool empty() const { return min > max; }
  void include(float v) {
    min = std::min(min, v);
    max = std::max(max, v);
  }
  void include(const ValueRange& r) {
    min = std::min(min, r.min);
    max = std::max(max, r.max);
  }
  friend bool operator==(const ValueRange&, const ValueRange&) = default;
};

}  // namespace deltacast
