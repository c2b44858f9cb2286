// Object partition, shape of the data subsets (paper Sec. 4.3.1, Figs. 10-12).
//
// A cube of data_voxels^3 voxels occupies [0, data_voxels]^3 (voxel units) and is cut into a grid
// of subsets (BlockGrid owned boxes, voxel i spanning [i, i + 1]). An orthographic camera with a
// square screen of screen_px^2 pixels looks along -z at the volume centre. With the Face view (the
// paper's) its view height is data_voxels, so a zero rotation is a full-screen image of the data's
// front face and a rotated cube runs off the screen: the counts then saturate at the screen. The
// Whole view's height is the cube's diagonal, sqrt(3) data_voxels, so no rotation clips it. The
// data is turned by `rotation` about its centre (the camera is turned the other way, which is the
// same thing); one ray per pixel centre is traced and every subset it passes through over a length
// of more than kMinSegmentVoxels is counted. The aggregate over rays is the paper's minimum
// redistribution size: every pixel of every node's local image. Serial and deterministic: counts,
// no clock.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "deltacast/enum_names.h"

namespace deltacast {

// Shorter pieces are corner or edge grazes, not pixels of a local image.
inline constexpr float kMinSegmentVoxels = 1e-3f;

enum class SimView { kFace, kWhole };
inline constexpr EnumTable<SimView, 2> kSimViews{
    "view", {{{SimView::kFace, "face"}, {SimView::kWhole, "whole"}}}};

struct ObjectPartitionSpec {
  int data_voxels = 64;
  int screen_px = 128;
  SimView view = SimView::kFace;
  glm::ivec3 counts{1};      // subsets along x, y, z (sim_subsets.h)
  glm::dmat3 rotation{1.0};  // data rotation about the volume centre (sim_rotation.h)
};

struct ObjectPartitionCount {
  int n = 0;                      // number of subsets
  std::int64_t covered_px = 0;    // pixels whose ray meets the data
  std::int64_t aggregate_px = 0;  // sum over rays of the subsets met
  std::int64_t max_node_px = 0;   // the largest local image (rays meeting one subset)
  double per_node_px() const { return static_cast<double>(aggregate_px) / n; }
};

// Throws UserError for a non-positive size or a grid with more subsets than voxels along an axis.
ObjectPartitionCount count_object_partition(const ObjectPartitionSpec& spec);

}  // namespace deltacast
