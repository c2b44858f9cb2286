#include "deltacast/sim_image_partition.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "deltacast/block_decomposition.h"
#include "deltacast/check.h"
#include "deltacast/grid.h"

namespace deltacast {

namespace {

// Subset index along one axis of every voxel slot; positions outside the lattice clamp to the
// outermost subset, as the header says.
std::vector<int> axis_lookup(const BlockGrid& grid, int axis) {
  const int dim = grid.dims[axis];
  std::vector<int> index(static_cast<std::size_t>(dim));
  for (int v = 0; v < dim; ++v) {
    glm::ivec3 voxel(0);
    voxel[axis] = v;
    index[static_cast<std::size_t>(v)] = grid.block_of_voxel(voxel)[axis];
  }
  return index;
}

int lookup(const std::vector<int>& index, double position) {
  const double last = static_cast<double>(index.size() - 1);
  const double slot = std::clamp(std::floor(position), 0.0, last);
  return index[static_cast<std::size_t>(slot)];
}

}  // namespace

ImagePartitionCount count_image_partition(const ImagePartitionSpec& spec) {
  if (spec.data_voxels < 1) {
    throw UserError("--data " + std::to_string(spec.data_voxels) +
                    " is not a volume size: give 1 or more voxels");
  }
  const int d = spec.data_voxels;
  const BlockGrid grid = make_block_grid(glm::ivec3(d), spec.counts);
  const std::vector<int> index[3] = {axis_lookup(grid, 0), axis_lookup(grid, 1),
                                     axis_lookup(grid, 2)};
  const glm::dvec3 centre(0.5 * d);
  const glm::dmat3& r = spec.rotation;
  std::vector<std::int64_t> leaving(static_cast<std::size_t>(grid.block_count()), 0);

  ImagePartitionCount count;
  count.n = grid.block_count();
  count.points = std::int64_t{d} * d * d;
  for (int k = 0; k < d; ++k) {
    for (int j = 0; j < d; ++j) {
      // The rotated position is linear in i: step along the first column of r.
      const glm::dvec3 row = r * (glm::dvec3(0.5, j + 0.5, k + 0.5) - centre) + centre;
      const glm::ivec3 before_jk(0, index[1][static_cast<std::size_t>(j)],
                                 index[2][static_cast<std::size_t>(k)]);
      for (int i = 0; i < d; ++i) {
        const glm::dvec3 q = row + static_cast<double>(i) * r[0];
        const glm::ivec3 before(index[0][static_cast<std::size_t>(i)], before_jk.y, before_jk.z);
        const glm::ivec3 after(lookup(index[0], q.x), lookup(index[1], q.y), lookup(index[2], q.z));
        if (after == before) continue;
        ++count.moved;
        ++leaving[static_cast<std::size_t>(grid.block_number(before))];
        const glm::ivec3 step = glm::abs(after - before);
        if (std::max({step.x, step.y, step.z}) > 1) ++count.beyond_adjacent;
      }
    }
  }
  for (const std::int64_t m : leaving) count.max_node_moved = std::max(count.max_node_moved, m);
  return count;
}

}  // namespace deltacast
