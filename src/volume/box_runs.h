// Reading a box of a volume stored x-fastest as runs of bytes (private to deltacast::volume).
//
// The box's x-runs are visited in increasing file order; runs adjacent in the file are merged up
// to kMaxRunBytes, so a reader holds at most one merged run of raw bytes besides the box's floats.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/grid.h"
#include "deltacast/scalar_type.h"

namespace deltacast::detail {

inline constexpr std::int64_t kMaxRunBytes = std::int64_t{4} << 20;

[[noreturn]] void refuse_non_finite(const std::string& path, const glm::ivec3& voxel, float value);

// Calls fetch(offset_bytes, span<std::byte>) for each merged run, offsets counted from the first
// sample of the volume and never decreasing; decodes the bytes and refuses non-finite values.
template <class Fetch>
std::vector<float> read_box_runs(const glm::ivec3& dims, ScalarType type, ByteOrder order,
                                 const Box3i& box, const std::string& path, Fetch&& fetch) {
  DELTACAST_CHECK(!box.empty());
  DELTACAST_CHECK(glm::all(glm::greaterThanEqual(box.lo, glm::ivec3(0))));
  DELTACAST_CHECK(glm::all(glm::lessThanEqual(box.hi, dims)));
  const auto sample_bytes = static_cast<std::int64_t>(scalar_size_bytes(type));
  const glm::ivec3 size = box.size();
  const std::int64_t row_samples = size.x;
  const std::int64_t row_bytes = row_samples * sample_bytes;
  const std::int64_t rows = std::int64_t{size.y} * size.z;
  const auto row_offset = [&](std::int64_t r) {
    const std::int64_t y = box.lo.y + r % size.y;
    const std::int64_t z = box.lo.z + r / size.y;
    return ((z * dims.y + y) * dims.x + box.lo.x) * sample_bytes;
  };

  std::vector<float> values(static_cast<std::size_t>(box.count()));
  std::vector<std::byte> bytes;
  for (std::int64_t r = 0; r < rows;) {
    const std::int64_t offset = row_offset(r);
    std::int64_t n = 1;
    while (r + n < rows && (n + 1) * row_bytes <= kMaxRunBytes &&
           row_offset(r + n) == offset + n * row_bytes) {
      ++n;
    }
    bytes.resize(static_cast<std::size_t>(n * row_bytes));
    fetch(offset, std::span<std::byte>(bytes));
    const std::span<float> out(values.data() + r * row_samples,
                               static_cast<std::size_t>(n * row_samples));
    decode_samples(bytes, type, order, out);
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!std::isfinite(out[i])) {
        const std::int64_t row = r + static_cast<std::int64_t>(i) / row_samples;
        const glm::ivec3 voxel(
            box.lo.x + static_cast<int>(static_cast<std::int64_t>(i) % row_samples),
            box.lo.y + static_cast<int>(row % size.y), box.lo.z + static_cast<int>(row / size.y));
        refuse_non_finite(path, voxel, out[i]);
      }
    }
    r += n;
  }
  return values;
}

}  // namespace deltacast::detail
