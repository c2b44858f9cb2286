// The samples of one ray, and which of them a block owns (DESIGN.md invariant 2).
//
// Sample k of a ray sits at position(k) = u_origin + (t0 + k * dt) * u_dir, evaluated in float
// exactly this way by every block, in continuous index space (voxel centres at integers, the
// lattice planes between voxels at half-integers). A block owns the samples whose positions lie in
// its half-open box [lo, hi). Because each coordinate of position(k) is monotone in k (float
// rounding is monotone), the owned samples form one run of k, found here exactly from the float
// positions, not from an intersection computed in real arithmetic: a ray nearly parallel to a
// block face can stay on the face for many samples, and every block must agree which owns them.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "deltacast/camera.h"
#include "deltacast/grid.h"

namespace deltacast {

struct SampleRay {
  glm::vec3 u_origin{0.0f};
  glm::vec3 u_dir{0.0f};    // index-space displacement per world unit along the ray
  glm::vec3 dir{0.0f};      // world direction, unit length
  float t0 = 0.0f;          // where the ray enters the volume, or 0 inside it
  float dt = 1.0f;          // world distance between samples
  std::int64_t k_max = -1;  // the last sample number the ray can have (inclusive)

  glm::vec3 position(std::int64_t k) const {
    const float t = t0 + static_cast<float>(k) * dt;
    return u_origin + t * u_dir;
  }
};

// Sets up a ray's samples in the volume; false when the ray misses it. Every block calls this
// with the same ray and grid and gets the same result.
bool make_sample_ray(const Ray& ray, const GridInfo& grid, float dt, SampleRay* out);
// The same with inv_spacing = 1.0f / grid.spacing given, also setting *inv_u_dir to
// 1.0f / out->u_dir (which the box's intersection takes).
bool make_sample_ray(const Ray& ray, const GridInfo& grid, const glm::vec3& inv_spacing, float dt,
                     SampleRay* out, glm::vec3* inv_u_dir);

struct SampleRun {
  std::int64_t begin = 0, end = 0;  // [begin, end)
  bool empty() const { return end <= begin; }
};

// The samples k in [0, k_max] with lo <= position(k) < hi on every axis.
SampleRun owned_samples(const SampleRay& ray, const glm::vec3& lo, const glm::vec3& hi);
// The same restricted to k in [from, to]: the intersection with that range, found without a
// search at an end whose sample already lies in the box.
SampleRun owned_samples(const SampleRay& ray, const glm::vec3& lo, const glm::vec3& hi,
                        std::int64_t from, std::int64_t to);

// The index-space box of a block's owned voxels: [lo - 0.5, hi - 0.5).
inline void owned_index_box(const Box3i& owned, glm::vec3* lo, glm::vec3* hi) {
  *lo = glm::vec3(owned.lo) - 0.5f;
  *hi = glm::vec3(owned.hi) - 0.5f;
}

}  // namespace deltacast
