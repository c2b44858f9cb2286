// Ray casting one block of the volume into its local image.
//
// Sample k of a ray is at t0 + k * dt (t0 where the ray enters the whole volume, or 0 when the
// ray starts inside it; dt = step_vox * the smallest voxel spacing), whatever block is rendering.
// A block takes the samples whose positions lie in its owned box, half-open along every axis, so
// the blocks of a decomposition together take every sample exactly once, and compositing their
// images front to back gives the one-block image (DESIGN.md invariants 1 and 2). In iso mode a
// surface crossing between samples k-1 and k belongs to the owner of sample k; the block reads
// sample k-1 through its ghost voxels.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "deltacast/camera.h"
#include "deltacast/grid.h"
#include "deltacast/image.h"
#include "deltacast/transfer_function.h"
#include "deltacast/voxel_block.h"

namespace deltacast {

enum class RenderMode { Dvr, Iso };

struct IsoSettings {
  float value = 0.5f;
  glm::vec3 colour{0.95f, 0.80f, 0.55f};
  float opacity = 1.0f;  // < 1 lets rays go on to the surfaces behind
  float ambient = 0.15f;
  float diffuse = 0.75f;
  float specular = 0.35f;
  float shininess = 40.0f;
};

struct RenderSettings {
  RenderMode mode = RenderMode::Iso;
  float step_vox = 0.5f;
  // A ray stops once its opacity reaches this; 1 never stops early (exact).
  float art_threshold = 0.98f;
  IsoSettings iso;
  TransferFunction tf = default_transfer_function();
  float opacity_unit = 0.0f;  // world units; 0 means the volume's largest extent / 128
};

struct RenderStats {
  std::uint64_t rays = 0;     // rays that met the owned box
  std::uint64_t samples = 0;  // samples taken (volume reads of owned positions)
};

// The step between samples in world units.
float step_world(const GridInfo& grid, const RenderSettings& settings);
// The opacity unit distance actually used (the settings' or the default).
float opacity_unit_world(const GridInfo& grid, const RenderSettings& settings);
// Ghost voxels a block needs for these settings.
int ghost_voxels(const RenderSettings& settings);

// Renders the samples of `owned` (voxel indices) seen by `camera`, reading `voxels` (which must
// hold owned plus ghost_voxels(settings) on every side, clamped to the volume). The image covers
// camera.bounding_rect of the owned box; pixels whose rays miss it are zero.
Image render_block(const Camera& camera, const VoxelBlock& voxels, const Box3i& owned,
                   const RenderSettings& settings, RenderStats* stats = nullptr);

// The world box of a block's owned voxels.
Box3f owned_world_box(const GridInfo& grid, const Box3i& owned);

// Entry and exit parameters of a ray with a box (slab method); empty when it misses.
struct Interval {
  float t0 = 0.0f, t1 = -1.0f;
  bool empty() const { return !(t1 >= t0); }
};
Interval intersect_box(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& lo,
                       const glm::vec3& hi);

}  // namespace deltacast
