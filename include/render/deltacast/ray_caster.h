// Ray casting one block of the volume into its local image.
//
// Sample k of a ray is at t0 + k * dt (t0 where the ray enters the whole volume, or 0 when the
// ray starts inside it; dt = step_vox * the smallest voxel spacing), whatever block is rendering.
// A block takes the samples whose positions lie in its owned box, half-open along every axis, so
// the blocks of a decomposition together take every sample exactly once, and compositing their
// images front to back gives the one-block image (DESIGN.md invariants 1 and 2). In iso mode a
// surface crossing between samples k-1 and k belongs to the owner of sample k; the block reads
// sample k-1 through its ghost voxels.
//
// Shaded dvr (RenderSettings::shade) lights each sample's premultiplied transfer-function colour
// with a headlight (src/render/shading.h): the gradient is the central difference of the
// interpolated field one voxel either side of the sample's global position, read through the
// ghost voxels, so every block lights a sample alike. Only colour changes, never opacity: the
// octree's transparent skips, the screen mask and adaptive termination are the same shaded or not.
//
// Accelerations, each named and switchable (RenderSettings):
// - octree: samples inside min/max octree nodes that cannot contribute are jumped over (k moves
//   forward on the same global grid), and pixels whose ray meets no node that can contribute
//   (the union of the contributing nodes' conservative screen rectangles) are not cast at all.
//   Exact: on and off give bit-identical images (DESIGN.md invariant 3). dvr skips a node when
//   StepTable::transparent_over(min, max); iso skips the samples after the first one in a node with
//   iso outside its range (max < iso or min >= iso), so every pair (k-1, k) that could hold a
//   crossing is still compared.
// - art_threshold: adaptive ray termination; 1 is exact.
// - adaptive: image-space adaptive sampling after Shu & Liu (isosceles right triangles over a
//   lattice of adaptive_lattice_px pixels, anchored at global screen multiples of it). A triangle
//   is split at the midpoint of its hypotenuse while the premultiplied channels of its corners
//   differ by more than adaptive_tolerance, or its corners disagree on hit (alpha > 0) or miss,
//   or all its corners miss but a ray inside it might meet an octree node that can contribute
//   (the node footprints are rasterised conservatively). Leaves are filled by barycentric
//   interpolation of their corners. Thin-feature rule: a pixel that full sampling renders with
//   alpha > 0 is never rendered as empty, because it either is cast or lies in a leaf whose three
//   corners all hit. The limit: a hole or a colour detail smaller than a leaf whose corners agree
//   within the tolerance can be smoothed over. Adaptive sampling is not exact and NOT partition
//   invariant (DESIGN.md invariant 1 holds only with adaptive off): each block decides its own
//   subdivision from its own colours.
// - threads: rows (or lattice squares) of the local image shared by worker threads, which a
//   BlockRenderer starts once and keeps for its frames; every thread count gives the identical
//   image.
#pragma once

#include <cstdint>
#include <memory>

#include <glm/glm.hpp>

#include "deltacast/camera.h"
#include "deltacast/enum_names.h"
#include "deltacast/grid.h"
#include "deltacast/image.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/transfer_function.h"
#include "deltacast/voxel_block.h"

namespace deltacast {

enum class RenderMode { Dvr, Iso };
inline constexpr EnumTable<RenderMode, 2> kRenderModes{
    "render mode", {{{RenderMode::Iso, "iso"}, {RenderMode::Dvr, "dvr"}}}};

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
  // dvr: light each sample's transfer-function colour with the headlight before compositing
  // (Blinn-Phong with iso's ambient, diffuse, specular and shininess; opacity unchanged).
  bool shade = false;
  bool octree = true;     // min/max octree skipping (exact)
  bool adaptive = false;  // adaptive image-space sampling (approximate)
  // Largest difference of a premultiplied channel between a leaf triangle's corners.
  float adaptive_tolerance = 0.05f;
  int adaptive_lattice_px = 8;  // coarse lattice spacing, a power of two in [1, 64]
  int threads = 1;              // worker threads in this rank, >= 1
};

// Counts of the work a render did. All but worker_cpu_s are the same for every --threads and on
// every machine (the node model prices them, node_model.h).
struct RenderStats {
  std::uint64_t rays = 0;     // rays with owned samples to visit (within the pixel's depths)
  std::uint64_t samples = 0;  // samples taken (volume reads of owned positions)
  // Rays traced: every pixel (or with adaptive the lattice points the subdivision asks for), less
  // those the octree's screen mask shows to be empty.
  std::uint64_t rays_cast = 0;
  std::uint64_t pixels = 0;  // pixels of the local image
  // Shadings, each a gradient (six trilinear reads) and a Blinn-Phong evaluation: iso, one per
  // crossing blended (with a refinement before it); shaded dvr, one per sample with nonzero
  // opacity accumulated. Unshaded dvr takes its colours from the transfer function alone.
  std::uint64_t shadings = 0;
  // Pixels of the local image that adaptive sampling filled by interpolation (not cast).
  std::uint64_t interpolated_px = 0;
  // CPU seconds the worker threads spent on a render (threads > 1), beside the calling thread's
  // own, which the caller measures.
  double worker_cpu_s = 0.0;

  void add(const RenderStats& o) {
    rays += o.rays;
    samples += o.samples;
    rays_cast += o.rays_cast;
    pixels += o.pixels;
    shadings += o.shadings;
    interpolated_px += o.interpolated_px;
    worker_cpu_s += o.worker_cpu_s;
  }
};

// The step between samples in world units.
float step_world(const GridInfo& grid, const RenderSettings& settings);
// The opacity unit distance actually used (the settings' or the default).
float opacity_unit_world(const GridInfo& grid, const RenderSettings& settings);
// Ghost voxels a block needs for these settings.
int ghost_voxels(const RenderSettings& settings);

namespace detail {
class BlockCaster;
class WorkerPool;
}  // namespace detail

// One block's renderer for fixed settings: what does not depend on the camera (the transfer
// function's step table, every octree node's skip flag and the levels skips jump by) is built
// once here and serves every frame. Renders the samples of `owned` (voxel indices), reading
// `voxels` (which must hold owned plus ghost_voxels(settings) on every side, clamped to the
// volume); `octree` must have been built from `voxels`. Both must outlive the renderer. Throws
// UserError for settings out of range (threads < 1, lattice not a power of two in [1, 64]).
class BlockRenderer {
 public:
  BlockRenderer(const VoxelBlock& voxels, const MinMaxOctree& octree, const Box3i& owned,
                const RenderSettings& settings);
  ~BlockRenderer();
  BlockRenderer(BlockRenderer&&) noexcept;
  BlockRenderer& operator=(BlockRenderer&&) noexcept;

  // The image covers camera.bounding_rect of the owned box; pixels whose rays miss it are zero.
  Image render(const Camera& camera, RenderStats* stats = nullptr) const;
  // The same pixels for the part of that rectangle inside `clip` (image partition renders a
  // block's rays for one screen tile at a time): each pixel is cast alone, so it equals the
  // unclipped image's pixel.
  Image render(const Camera& camera, const Rect& clip, RenderStats* stats = nullptr) const;

 private:
  Box3i owned_;
  std::unique_ptr<detail::BlockCaster> caster_;
  std::unique_ptr<detail::WorkerPool> pool_;  // settings.threads - 1 threads, across frames
};

// One frame of a BlockRenderer made for this call: the same image, with the set-up paid each time.
Image render_block(const Camera& camera, const VoxelBlock& voxels, const MinMaxOctree& octree,
                   const Box3i& owned, const RenderSettings& settings,
                   RenderStats* stats = nullptr);
// The same, building the octree for this call (when octree or adaptive is on).
Image render_block(const Camera& camera, const VoxelBlock& voxels, const Box3i& owned,
                   const RenderSettings& settings, RenderStats* stats = nullptr);

// The world box of a block's owned voxels.
Box3f owned_world_box(const GridInfo& grid, const Box3i& owned);

}  // namespace deltacast
