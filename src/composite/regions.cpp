#include "deltacast/regions.h"

#include <string>

namespace deltacast {
namespace {

// splitmix64 (Steele, Lea, Flood 2014): tiny, fully specified, so a seed gives the same
// assignment on every platform and standard library, which std::shuffle does not promise.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) without modulo bias, by rejecting the top partial range.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t threshold = (0 - n) % n;  // == 2^64 mod n
    for (;;) {
      const std::uint64_t r = next();
      if (r >= threshold) return r % n;
    }
  }

 private:
  std::uint64_t state_;
};

std::vector<int> interleaved(const RegionGrid& grid, int ranks) {
  const int columns = grid.columns();
  const bool rotate_rows = columns % ranks == 0;
  std::vector<int> owner(static_cast<std::size_t>(grid.count()));
  for (int row = 0; row < grid.rows(); ++row) {
    for (int column = 0; column < columns; ++column) {
      const std::int64_t i = std::int64_t{row} * columns + column + (rotate_rows ? row : 0);
      owner[static_cast<std::size_t>(row * columns + column)] = static_cast<int>(i % ranks);
    }
  }
  return owner;
}

std::vector<int> random_interleaved(const RegionGrid& grid, int ranks, std::uint64_t seed) {
  std::vector<int> owner(static_cast<std::size_t>(grid.count()));
  for (std::size_t i = 0; i < owner.size(); ++i) {
    owner[i] = static_cast<int>(i % static_cast<std::size_t>(ranks));
  }
  SplitMix64 rng(seed);
  for (std::size_t i = owner.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng.below(i));
    std::swap(owner[i - 1], owner[j]);
  }
  return owner;
}

std::vector<int> contiguous(const RegionGrid& grid, int ranks) {
  const std::int64_t count = grid.count();
  std::vector<int> owner(static_cast<std::size_t>(count));
  for (int rank = 0; rank < ranks; ++rank) {
    const std::int64_t begin = count * rank / ranks;
    const std::int64_t end = count * (rank + 1) / ranks;
    for (std::int64_t i = begin; i < end; ++i) owner[static_cast<std::size_t>(i)] = rank;
  }
  return owner;
}

}  // namespace

Rect RegionGrid::rect(int region) const {
  DELTACAST_CHECK_GE(region, 0);
  DELTACAST_CHECK_LT(region, count());
  const int x0 = (region % columns()) * region_px;
  const int y0 = (region / columns()) * region_px;
  return Rect{x0, y0, std::min(x0 + region_px, width_px), std::min(y0 + region_px, height_px)};
}

RegionGrid make_region_grid(int width_px, int height_px, int region_px) {
  if (width_px <= 0 || height_px <= 0) {
    throw UserError("image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                    " is not valid: width and height must be positive");
  }
  if (region_px <= 0) {
    throw UserError("region size " + std::to_string(region_px) +
                    " is not valid: it must be a positive number of pixels");
  }
  return RegionGrid{width_px, height_px, region_px};
}

int auto_region_px(int width_px, int height_px, int ranks) {
  DELTACAST_CHECK_GE(width_px, 1);
  DELTACAST_CHECK_GE(height_px, 1);
  DELTACAST_CHECK_GE(ranks, 1);
  const std::int64_t pixels = std::int64_t{width_px} * height_px;
  const std::int64_t wanted = std::int64_t{kAutoRegionsPerRank} * ranks;
  // The largest side s with s^2 * wanted <= pixels, so that about pixels / s^2 >= wanted.
  int side = kAutoRegionMaxPx;
  while (side > 1 && std::int64_t{side} * side * wanted > pixels) --side;
  return side;
}

std::vector<int> assign_regions(const RegionGrid& grid, int ranks, Assignment assignment,
                                std::uint64_t seed) {
  DELTACAST_CHECK_GE(ranks, 1);
  DELTACAST_CHECK_GE(grid.region_px, 1);
  switch (assignment) {
    case Assignment::Interleaved:
      return interleaved(grid, ranks);
    case Assignment::Random:
      return random_interleaved(grid, ranks, seed);
    case Assignment::Contiguous:
      return contiguous(grid, ranks);
  }
  detail::check_failed(__FILE__, __LINE__, "unknown Assignment value");
}

std::vector<int> regions_overlapping(const RegionGrid& grid, const Rect& rect) {
  const Rect clipped = intersect(rect, grid.screen());
  std::vector<int> regions;
  if (clipped.empty()) return regions;
  const int c0 = clipped.x0 / grid.region_px, c1 = (clipped.x1 - 1) / grid.region_px;
  const int r0 = clipped.y0 / grid.region_px, r1 = (clipped.y1 - 1) / grid.region_px;
  regions.reserve(static_cast<std::size_t>((c1 - c0 + 1) * (r1 - r0 + 1)));
  for (int row = r0; row <= r1; ++row) {
    for (int column = c0; column <= c1; ++column) regions.push_back(row * grid.columns() + column);
  }
  return regions;
}

std::vector<int> regions_of(const std::vector<int>& owner, int rank) {
  std::vector<int> regions;
  for (std::size_t i = 0; i < owner.size(); ++i) {
    if (owner[i] == rank) regions.push_back(static_cast<int>(i));
  }
  return regions;
}

Assignment parse_assignment(std::string_view text) {
  return parse_enum(kAssignments, text);
}

std::string_view to_string(Assignment assignment) {
  return name_of(kAssignments, assignment);
}

}  // namespace deltacast
