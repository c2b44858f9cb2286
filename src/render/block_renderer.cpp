// BlockRenderer: a block's frame, its rows shared out to the render threads (workers.h), with the
// contribution mask or adaptive sampling choosing the rays; and the render settings' derived
// quantities (step, opacity unit, ghost width).
#include "deltacast/ray_caster.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <vector>

#include "adaptive_sampling.h"
#include "block_caster.h"
#include "contribution_mask.h"
#include "workers.h"

namespace deltacast {

float step_world(const GridInfo& grid, const RenderSettings& settings) {
  const float min_spacing = std::min({grid.spacing.x, grid.spacing.y, grid.spacing.z});
  return settings.step_vox * min_spacing;
}

float opacity_unit_world(const GridInfo& grid, const RenderSettings& settings) {
  if (settings.opacity_unit > 0.0f) return settings.opacity_unit;
  const glm::vec3 extent = glm::vec3(grid.dims) * grid.spacing;
  return std::max({extent.x, extent.y, extent.z}) / 128.0f;
}

int ghost_voxels(const RenderSettings& settings) {
  // Shaded dvr reads one voxel either side of an owned sample for its gradient, which is within
  // what the previous sample and the isosurface's refinement already need.
  return VoxelBlock::ghost_for_reach(settings.step_vox);
}

Box3f owned_world_box(const GridInfo& grid, const Box3i& owned) {
  return {grid.world_of_index(owned.lo), grid.world_of_index(owned.hi)};
}

namespace {

void check_settings(const RenderSettings& settings) {
  if (settings.threads < 1) {
    std::ostringstream s;
    s << "threads " << settings.threads << " is not a thread count: give 1 or more";
    throw UserError(s.str());
  }
  const int l = settings.adaptive_lattice_px;
  if (settings.adaptive && (l < 1 || l > 64 || (l & (l - 1)) != 0)) {
    std::ostringstream s;
    s << "adaptive lattice " << l << " px is not a power of two in [1, 64]";
    throw UserError(s.str());
  }
}

// Rows taken at a time from a band's counter: few enough that the bands even out at the end.
constexpr int kRowsPerTake = 2;

// The depths of a pixel without a mask: all of the ray.
constexpr glm::vec2 kAllDepths(-std::numeric_limits<float>::infinity(),
                               std::numeric_limits<float>::infinity());

// Every row of `rect`, shared out to `pool`'s threads; each pixel is computed alone, so the
// image does not depend on the thread count. The rows are cut into one contiguous band per
// worker, which it works through from the top, and a worker whose band is done takes rows from
// the next bands that are not: neighbouring rows read the same bricks, and on one core they share
// its cache (rows dealt out one at a time left each core's cache holding the whole frame's
// bricks). With `mask`, pixels it leaves unmarked are not cast: their rays are exactly empty, and
// the image already holds zero there.

void cast_rows(const Camera& camera, const detail::BlockCaster& caster,
               const detail::ContributionMask* mask, detail::WorkerPool* pool, Image& image,
               RenderStats& stats) {
  const Rect rect = image.rect();
  const int workers = std::max(std::min(pool ? pool->threads() : 1, rect.height()), 1);
  struct alignas(64) Band {
    std::atomic<int> next{0};
    int end = 0;
  };
  std::vector<Band> bands(static_cast<std::size_t>(workers));
  for (int b = 0; b < workers; ++b) {
    const auto edge = [&](int i) {
      return rect.y0 + static_cast<int>(std::int64_t{rect.height()} * i / workers);
    };
    bands[static_cast<std::size_t>(b)].next = edge(b);
    bands[static_cast<std::size_t>(b)].end = edge(b + 1);
  }
  // The rays' column terms (Camera::ray_of), once a frame.
  std::vector<glm::vec3> column_terms(static_cast<std::size_t>(rect.width()));
  for (int x = rect.x0; x < rect.x1; ++x) {
    column_terms[static_cast<std::size_t>(x - rect.x0)] = camera.ray_column(x);
  }
  std::atomic<int> next_worker{0};
  const auto work = [&](RenderStats& local) {
    const int own = next_worker++;
    for (int i = 0; i < workers; ++i) {
      Band& band = bands[static_cast<std::size_t>((own + i) % workers)];
      for (int y0 = band.next.fetch_add(kRowsPerTake); y0 < band.end;
           y0 = band.next.fetch_add(kRowsPerTake)) {
        for (int y = y0; y < std::min(y0 + kRowsPerTake, band.end); ++y) {
          // The row's pixels to cast two at a time (BlockCaster::cast_pair: the same colours as
          // one at a time), the last one alone; with a mask only within its columns.
          const auto depths = [&](int x) { return mask ? mask->depths(x, y) : kAllDepths; };
          const glm::ivec2 columns = mask ? mask->columns(y) : glm::ivec2(rect.x0, rect.x1);
          const glm::vec3 row = camera.ray_row(y);
          const auto ray = [&](int x) {
            return camera.ray_of(column_terms[static_cast<std::size_t>(x - rect.x0)], row);
          };
          int waiting = -1;
          for (int x = columns.x; x < columns.y; ++x) {
            if (mask && !mask->marked(x, y)) continue;
            ++local.rays_cast;
            if (waiting < 0) {
              waiting = x;
              continue;
            }
            caster.cast_pair(ray(waiting), depths(waiting), ray(x), depths(x), local,
                             &image.at(waiting, y), &image.at(x, y));
            waiting = -1;
          }
          if (waiting >= 0) {
            image.at(waiting, y) = caster.cast(ray(waiting), local, depths(waiting));
          }
        }
      }
    }
  };
  detail::run_workers(pool, workers, work, stats);
}

// One frame of `caster`'s block seen by `camera`, on `pool`'s threads (the calling one alone
// without).
Image render_image(const Camera& camera, const detail::BlockCaster& caster, const Box3i& owned,
                   detail::WorkerPool* pool, RenderStats* stats, const Rect* clip = nullptr) {
  const RenderSettings& settings = caster.settings();
  Rect rect = camera.bounding_rect(owned_world_box(caster.grid(), owned));
  if (clip) rect = intersect(rect, *clip);
  Image image(rect);
  if (rect.empty() || owned.empty()) return image;
  RenderStats local;
  local.pixels = static_cast<std::uint64_t>(rect.area());
  if (settings.adaptive) {
    detail::cast_adaptive(camera, caster, pool, image, local);
  } else {
    // Empty screen space is skipped with the octree, exactly (contribution_mask.h).
    std::optional<detail::ContributionMask> mask;
    if (settings.octree) mask.emplace(camera, caster, rect, pool, &local);
    cast_rows(camera, caster, mask ? &*mask : nullptr, pool, image, local);
  }
  if (stats) stats->add(local);
  return image;
}

}  // namespace

BlockRenderer::BlockRenderer(const VoxelBlock& voxels, const MinMaxOctree& octree,
                             const Box3i& owned, const RenderSettings& settings)
    : owned_(owned) {
  check_settings(settings);
  caster_ = std::make_unique<detail::BlockCaster>(voxels, &octree, owned, settings);
  if (settings.threads > 1) pool_ = std::make_unique<detail::WorkerPool>(settings.threads);
}

BlockRenderer::~BlockRenderer() = default;
BlockRenderer::BlockRenderer(BlockRenderer&&) noexcept = default;
BlockRenderer& BlockRenderer::operator=(BlockRenderer&&) noexcept = default;

Image BlockRenderer::render(const Camera& camera, RenderStats* stats) const {
  return render_image(camera, *caster_, owned_, pool_.get(), stats);
}

Image BlockRenderer::render(const Camera& camera, const Rect& clip, RenderStats* stats) const {
  return render_image(camera, *caster_, owned_, pool_.get(), stats, &clip);
}

Image render_block(const Camera& camera, const VoxelBlock& voxels, const MinMaxOctree& octree,
                   const Box3i& owned, const RenderSettings& settings, RenderStats* stats) {
  return BlockRenderer(voxels, octree, owned, settings).render(camera, stats);
}

Image render_block(const Camera& camera, const VoxelBlock& voxels, const Box3i& owned,
                   const RenderSettings& settings, RenderStats* stats) {
  check_settings(settings);
  std::optional<detail::WorkerPool> pool;
  if (settings.threads > 1) pool.emplace(settings.threads);
  detail::WorkerPool* const threads = pool ? &*pool : nullptr;
  if (settings.octree || settings.adaptive) {
    const MinMaxOctree octree(voxels);
    return render_image(camera, detail::BlockCaster(voxels, &octree, owned, settings), owned,
                        threads, stats);
  }
  return render_image(camera, detail::BlockCaster(voxels, nullptr, owned, settings), owned, threads,
                      stats);
}

}  // namespace deltacast
