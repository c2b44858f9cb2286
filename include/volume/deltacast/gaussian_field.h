// The paper's analytic test data: a sum of Gaussian point and line sources over the unit cube.
//
//   value(p) = sum over points of A * exp(-|p - c|^2 / (2 s^2))
//            + sum over lines of A * exp(-dist(p, [a, b])^2 / (2 s^2))
// with positions and sigmas in world units (the unit cube); dist is to the segment, so past an end
// it is the distance to that end point.
//
// A term whose exponent |d|^2 / (2 s^2) reaches kGaussianCutoffExponent (beyond ~5.7 sigma, where
// it is below 1.2e-7 of its amplitude, under float resolution of a value near the amplitude) counts
// as exactly 0. Empty space is then exactly 0, which lets the renderer's min/max octree skip it,
// and sample_field visits each source only within its support. value() and sample_field() apply the
// same rule in the same order, so they agree at voxel centres.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/grid.h"

namespace deltacast {

inline constexpr float kGaussianCutoffExponent = 16.0f;

struct PointSource {
  glm::vec3 centre{0.5f};
  float amplitude = 1.0f;
  float sigma = 0.1f;
};

struct LineSource {
  glm::vec3 a{0.0f}, b{1.0f};
  float amplitude = 1.0f;
  float sigma = 0.05f;
};

struct GaussianField {
  std::vector<PointSource> points;
  std::vector<LineSource> lines;

  float value(const glm::vec3& p) const;
};

// The built-in set: a few point and line sources, mostly empty space, that read well as an
// isosurface at 0.5 and under the default transfer function from 64^3 to 512^3.
GaussianField default_gaussian_field();

// Parses the sources file format (JSON):
//   {"points": [{"centre": [x,y,z], "amplitude": A, "sigma": s}, ...],
//    "lines":  [{"a": [x,y,z], "b": [x,y,z], "amplitude": A, "sigma": s}, ...]}
// Throws UserError naming `source_name` and the bad field (values quoted, at most 80
// characters); also for text over kMaxSourcesBytes or nested deeper than kMaxSourcesDepth.
inline constexpr std::size_t kMaxSourcesBytes = std::size_t{1} << 20;
inline constexpr int kMaxSourcesDepth = 8;
GaussianField parse_gaussian_sources(const std::string& json_text, const std::string& source_name);
GaussianField load_gaussian_sources(const std::string& path);

// Values at the voxel centres of `box` (which must lie inside grid.dims), x fastest.
std::vector<float> sample_field(const GaussianField& field, const GridInfo& grid, const Box3i& box);

}  // namespace deltacast
