#include "adaptive_sampling.h"

namespace deltacast::detail {

void cast_adaptive(const Camera& camera, const BlockCaster& caster, const RenderSettings& settings,
                   Image& image, RenderStats& stats) {
  (void)settings;
  const Rect rect = image.rect();
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x) image.at(x, y) = caster.cast(camera.ray(x, y), stats);
  stats.rays_cast += static_cast<std::uint64_t>(rect.area());
}

}  // namespace deltacast::detail
