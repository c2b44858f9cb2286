// The volume's lattice and its place in world space.
//
// Voxel i has its centre at origin + (i + 0.5) * spacing; the volume's box runs from origin to
// origin + dims * spacing. Index boxes are half-open: [lo, hi).
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

namespace deltacast {

struct Box3i {
  glm::ivec3 lo{0}, hi{0};

  glm::ivec3 size() const { return glm::max(hi - lo, glm::ivec3(0)); }
  std::int64_t count() const {
    const glm::ivec3 s = size();
    return std::int64_t{s.x} * s.y * s.z;
  }
  bool empty() const { return hi.x <= lo.x || hi.y <= lo.y || hi.z <= lo.z; }
  bool contains(const glm::ivec3& i) const {
    return i.x >= lo.x && i.y >= lo.y && i.z >= lo.z && i.x < hi.x && i.y < hi.y && i.z < hi.z;
  }
  friend bool operator==(const Box3i&, const Box3i&) = default;
};

// World-space axis-aligned box [lo, hi].
struct Box3f {
  glm::vec3 lo{0.0f}, hi{0.0f};
};

struct GridInfo {
  glm::ivec3 dims{0};
  glm::vec3 origin{0.0f};
  glm::vec3 spacing{1.0f};

  std::int64_t voxel_count() const { return std::int64_t{dims.x} * dims.y * dims.z; }
  Box3f world_box() const { return {origin, origin + glm::vec3(dims) * spacing}; }
  // World position of the lattice plane between voxels i-1 and i along each axis.
  glm::vec3 world_of_index(const glm::ivec3& i) const { return origin + glm::vec3(i) * spacing; }
  glm::vec3 voxel_centre(const glm::ivec3& i) const {
    return origin + (glm::vec3(i) + 0.5f) * spacing;
  }
};

// The analytic volumes fill the unit cube.
inline GridInfo unit_cube_grid(const glm::ivec3& dims) {
  return {dims, glm::vec3(0.0f), glm::vec3(1.0f) / glm::vec3(dims)};
}

}  // namespace deltacast
