// The dvr sample loop's floor (dvr_floor_bench.cpp): rays across lanes (packets) instead of
// samples along one ray, each lane doing the caster's operations per sample in its order, so that
// each ray's colour is the caster's bit for bit. Kernels for AVX2 (8 rays a packet) and AVX-512
// (16), each in a file of its own compiled for its instruction set.
#pragma once

#include <cstdint>
#include <vector>

namespace deltacast::bench {

// A block holding the whole volume (lo corner 0), and the step table, as the caster reads them.
struct FloorBlock {
  const float* base = nullptr;
  int size_x = 0, size_y = 0;  // strides: voxels per row, rows per slice
  float hi_x = 0, hi_y = 0, hi_z = 0;
  float cap_x = 0, cap_y = 0, cap_z = 0;
  const float* entries = nullptr;  // StepTable::data()
  float index_lo = 0, index_scale = 1, index_last = 0;
  float dt = 0, art = 1;
};

// Rays in structure-of-arrays form, padded with copies of the last ray to a multiple of 16: the
// caster's RaySetup per ray and its owned run [k_lo, k_hi].
struct FloorRays {
  std::vector<float> ox, oy, oz, dx, dy, dz, t0;
  std::vector<std::int32_t> k_lo, k_hi;
  int count = 0;  // rays before padding
};

// Each ray's premultiplied RGBA into rgba (4 floats a ray); returns the samples taken.
std::uint64_t floor_packets8(const FloorBlock& b, const FloorRays& rays, float* rgba);
std::uint64_t floor_packets16(const FloorBlock& b, const FloorRays& rays, float* rgba);

}  // namespace deltacast::bench
