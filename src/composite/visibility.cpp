#include "deltacast/visibility.h"

#include <algorithm>
#include <cstdlib>
#include <numeric>

#include "deltacast/block_decomposition.h"
#include "deltacast/check.h"

namespace deltacast {

glm::ivec3 clamp_eye_block(const glm::ivec3& eye_slab, const glm::ivec3& counts) {
  DELTACAST_CHECK(counts.x > 0 && counts.y > 0 && counts.z > 0);
  return glm::clamp(eye_slab, glm::ivec3(0), counts - 1);
}

std::vector<int> visibility_order(const glm::ivec3& counts, const glm::ivec3& eye_block) {
  DELTACAST_CHECK(counts.x > 0 && counts.y > 0 && counts.z > 0);
  const int n = counts.x * counts.y * counts.z;
  std::vector<int> distance(static_cast<std::size_t>(n));
  for (int i = 0; i < counts.x; ++i) {
    for (int j = 0; j < counts.y; ++j) {
      for (int k = 0; k < counts.z; ++k) {
        const int b = (i * counts.y + j) * counts.z + k;
        distance[static_cast<std::size_t>(b)] =
            std::abs(i - eye_block.x) + std::abs(j - eye_block.y) + std::abs(k - eye_block.z);
      }
    }
  }
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const int da = distance[static_cast<std::size_t>(a)];
    const int db = distance[static_cast<std::size_t>(b)];
    return da != db ? da < db : a < b;
  });
  return order;
}

std::vector<int> visibility_rank(const std::vector<int>& order) {
  std::vector<int> rank(order.size(), -1);
  for (std::size_t position = 0; position < order.size(); ++position) {
    const int block = order[position];
    DELTACAST_CHECK(block >= 0 && static_cast<std::size_t>(block) < order.size());
    DELTACAST_CHECK_EQ(rank[static_cast<std::size_t>(block)], -1);
    rank[static_cast<std::size_t>(block)] = static_cast<int>(position);
  }
  return rank;
}

glm::ivec3 eye_slab(const BlockGrid& blocks, const GridInfo& grid, const glm::vec3& world) {
  // The same arithmetic as the ray caster's sample positions (continuous index space, voxel
  // centres at integers, block faces at begin - 0.5), so that an eye on a block face falls in the
  // block that owns the first samples of its rays.
  const glm::vec3 u = (world - grid.origin) * (1.0f / grid.spacing) - 0.5f;
  glm::ivec3 slab(0);
  for (int a = 0; a < 3; ++a) {
    const int count = blocks.counts[a];
    if (u[a] < -0.5f) {
      slab[a] = -1;
      continue;
    }
    int i = 0;
    while (i < count &&
           static_cast<float>(block_begin(blocks.dims[a], count, i + 1)) - 0.5f <= u[a]) {
      ++i;
    }
    slab[a] = i;  // == count past the last slab
  }
  return slab;
}

}  // namespace deltacast
