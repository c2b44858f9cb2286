// Internal to deltacast::render: adaptive image-space sampling of one block's image (the contract
// is in ray_caster.h, RenderSettings::adaptive).
#pragma once

#include "block_caster.h"
#include "workers.h"

namespace deltacast::detail {

// Fills every pixel of `image` (its rect is the block's bounding rectangle), casting rays only at
// the lattice points the subdivision asks for, on `pool`'s threads (the calling one alone
// without); adds to stats.rays_cast, rays and samples.
void cast_adaptive(const Camera& camera, const BlockCaster& caster, WorkerPool* pool, Image& image,
                   RenderStats& stats);

}  // namespace deltacast::detail
