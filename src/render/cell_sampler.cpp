#include "cell_sampler.h"

namespace deltacast::detail {

CellSampler::CellSampler(const VoxelBlock& voxels) {
  const GridInfo& grid = voxels.grid();
  const glm::ivec3 size = voxels.box().size();
  const glm::ivec3 lo = voxels.box().lo;
  base_ = voxels.values().data();
  sy_ = size.x;
  sz_ = static_cast<std::ptrdiff_t>(size.x) * size.y;
  offset0_ = -(lo.x + lo.y * sy_ + lo.z * sz_);
  const glm::ivec3 step = glm::min(grid.dims - 1, glm::ivec3(1));
  dx_ = step.x;
  dy_ = step.y * sy_;
  dz_ = step.z * sz_;
  hi_x_ = static_cast<float>(grid.dims.x - 1);
  hi_y_ = static_cast<float>(grid.dims.y - 1);
  hi_z_ = static_cast<float>(grid.dims.z - 1);
  const glm::ivec3 cap = glm::max(grid.dims - 2, glm::ivec3(0));
  cap_x_ = cap.x;
  cap_y_ = cap.y;
  cap_z_ = cap.z;
  hi4_ = _mm_setr_ps(hi_x_, hi_y_, hi_z_, 0.0f);
  cap4_ = _mm_setr_ps(static_cast<float>(cap_x_), static_cast<float>(cap_y_),
                      static_cast<float>(cap_z_), 0.0f);
  hi4_x_ = _mm_set1_ps(hi_x_);
  hi4_y_ = _mm_set1_ps(hi_y_);
  hi4_z_ = _mm_set1_ps(hi_z_);
  cap4_x_ = _mm_set1_ps(static_cast<float>(cap_x_));
  cap4_y_ = _mm_set1_ps(static_cast<float>(cap_y_));
  cap4_z_ = _mm_set1_ps(static_cast<float>(cap_z_));
  lo4_x_ = _mm_set1_epi32(lo.x);
  lo4_y_ = _mm_set1_epi32(lo.y);
  lo4_z_ = _mm_set1_epi32(lo.z);
  size4_x_ = _mm_set1_epi32(size.x);
  size4_y_ = _mm_set1_epi32(size.y);
  count_ = static_cast<std::ptrdiff_t>(voxels.values().size());
  dims_ = grid.dims;
  lo_ = lo;
  size_ = size;
}

}  // namespace deltacast::detail
