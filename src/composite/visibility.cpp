#include "deltacast/visibility.h"

#include <algorithm>
#include <cstdlib>
#include <numeric>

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

}  // namespace deltacast
