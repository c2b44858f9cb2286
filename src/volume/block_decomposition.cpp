#include "deltacast/block_decomposition.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <tuple>

#include "deltacast/check.h"

namespace deltacast {

namespace {

// True when (a, b, c), ordered a >= b >= c, is more nearly cubic than the best so far: compare the
// ratios a/c exactly by cross-multiplication, then the sums of squares.
bool more_cubic(const glm::ivec3& f, const glm::ivec3& best) {
  const std::int64_t lhs = std::int64_t{f.x} * best.z;
  const std::int64_t rhs = std::int64_t{best.x} * f.z;
  if (lhs != rhs) return lhs < rhs;
  const auto sum_sq = [](const glm::ivec3& v) {
    return std::int64_t{v.x} * v.x + std::int64_t{v.y} * v.y + std::int64_t{v.z} * v.z;
  };
  return sum_sq(f) < sum_sq(best);
}

char axis_name(int axis) {
  return static_cast<char>('x' + axis);
}

std::string triple_text(const glm::ivec3& v, char sep) {
  std::ostringstream s;
  s << v.x << sep << v.y << sep << v.z;
  return s.str();
}

// The block containing voxel v along one axis (v already clamped to [0, dim)).
int block_along_axis(int dim, int count, int v) {
  const int base = dim / count;
  const int rem = dim % count;
  const int big_span = rem * (base + 1);  // voxels in the first rem blocks, one voxel longer
  if (v < big_span) return v / (base + 1);
  return rem + (v - big_span) / base;
}

}  // namespace

glm::ivec3 near_cubic_factorization(int n) {
  DELTACAST_CHECK_GE(n, 1);
  glm::ivec3 best(n, 1, 1);
  // Enumerate c <= b <= a with a*b*c == n; c runs to cbrt(n) and b to sqrt(n/c).
  for (int c = 1; std::int64_t{c} * c * c <= n; ++c) {
    if (n % c != 0) continue;
    const int m = n / c;
    for (int b = c; std::int64_t{b} * b <= m; ++b) {
      if (m % b != 0) continue;
      const glm::ivec3 f(m / b, b, c);
      if (more_cubic(f, best)) best = f;
    }
  }
  return best;
}

glm::ivec3 default_block_counts(const glm::ivec3& dims, int n) {
  DELTACAST_CHECK_GE(n, 1);
  glm::ivec3 best(0);
  double best_ratio = 0.0;
  std::int64_t best_sum_sq = 0;
  for (int a = 1; a <= n; ++a) {
    if (n % a != 0 || a > dims.x) continue;
    for (int b = 1; b <= n / a; ++b) {
      if ((n / a) % b != 0 || b > dims.y) continue;
      const int c = n / a / b;
      if (c > dims.z) continue;
      const glm::ivec3 f(a, b, c);
      const glm::dvec3 extent = glm::dvec3(dims) / glm::dvec3(f);
      const double ratio =
          std::max({extent.x, extent.y, extent.z}) / std::min({extent.x, extent.y, extent.z});
      const std::int64_t sum_sq = std::int64_t{a} * a + std::int64_t{b} * b + std::int64_t{c} * c;
      const bool better =
          best.x == 0 || ratio < best_ratio ||
          (ratio == best_ratio &&
           (sum_sq < best_sum_sq ||
            (sum_sq == best_sum_sq && std::tie(f.x, f.y, f.z) > std::tie(best.x, best.y, best.z))));
      if (better) {
        best = f;
        best_ratio = ratio;
        best_sum_sq = sum_sq;
      }
    }
  }
  return best.x == 0 ? near_cubic_factorization(n) : best;
}

int block_begin(int dim, int count, int i) {
  DELTACAST_CHECK_GE(count, 1);
  DELTACAST_CHECK_GE(i, 0);
  DELTACAST_CHECK_LE(i, count);
  return i * (dim / count) + std::min(i, dim % count);
}

glm::ivec3 BlockGrid::block_index(int number) const {
  DELTACAST_CHECK_GE(number, 0);
  DELTACAST_CHECK_LT(number, block_count());
  const int k = number % counts.z;
  const int j = (number / counts.z) % counts.y;
  const int i = number / (counts.z * counts.y);
  return {i, j, k};
}

Box3i BlockGrid::owned(int number) const {
  const glm::ivec3 b = block_index(number);
  Box3i box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = block_begin(dims[a], counts[a], b[a]);
    box.hi[a] = block_begin(dims[a], counts[a], b[a] + 1);
  }
  return box;
}

Box3i BlockGrid::stored(int number, int ghost) const {
  DELTACAST_CHECK_GE(ghost, 0);
  const Box3i o = owned(number);
  return {glm::max(o.lo - ghost, glm::ivec3(0)), glm::min(o.hi + ghost, dims)};
}

glm::ivec3 BlockGrid::block_of_voxel(const glm::ivec3& v) const {
  const glm::ivec3 c = glm::clamp(v, glm::ivec3(0), dims - 1);
  glm::ivec3 b;
  for (int a = 0; a < 3; ++a) b[a] = block_along_axis(dims[a], counts[a], c[a]);
  return b;
}

BlockGrid make_block_grid(const glm::ivec3& dims, const glm::ivec3& counts) {
  for (int a = 0; a < 3; ++a) {
    if (dims[a] < 1) {
      throw UserError("volume size " + triple_text(dims, 'x') + " has " + std::to_string(dims[a]) +
                      " voxels along " + axis_name(a) + "; every size must be at least 1");
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (counts[a] < 1) {
      throw UserError("--blocks " + triple_text(counts, ',') + " puts " +
                      std::to_string(counts[a]) + " blocks along " + axis_name(a) +
                      "; block counts must be positive integers");
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (counts[a] > dims[a]) {
      throw UserError("--blocks " + triple_text(counts, ',') + " puts " +
                      std::to_string(counts[a]) + " blocks along " + axis_name(a) +
                      " but the volume has only " + std::to_string(dims[a]) + " voxels there");
    }
  }
  const std::int64_t total = std::int64_t{counts.x} * counts.y * counts.z;
  if (total > std::numeric_limits<int>::max()) {
    throw UserError("--blocks " + triple_text(counts, ',') + " makes " + std::to_string(total) +
                    " blocks; at most " + std::to_string(std::numeric_limits<int>::max()) +
                    " are accepted");
  }
  BlockGrid grid;
  grid.counts = counts;
  grid.dims = dims;
  return grid;
}

}  // namespace deltacast
