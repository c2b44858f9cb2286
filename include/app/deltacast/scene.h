// What a run sets up from its options before the first frame: the camera's defaults, each rank's
// share of the volume, and the render settings fitted to the data's value range.
#pragma once

#include "deltacast/block_decomposition.h"
#include "deltacast/camera.h"
#include "deltacast/communicator.h"
#include "deltacast/grid.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/options.h"
#include "deltacast/ray_caster.h"
#include "deltacast/value_range.h"
#include "deltacast/voxel_block.h"

namespace deltacast {

// The camera of the options with its defaults filled in for this volume: look-at at the box's
// centre and an oblique eye from which the whole box fits the view.
CameraSpec resolve_camera(const Options& options, const GridInfo& grid);

// The camera of frame `frame`: from the --camera-path keys, else `start` orbited by --orbit.
CameraSpec frame_camera(const Options& options, const CameraSpec& start, int frame);

// What one rank holds of the volume.
struct RankScene {
  GridInfo grid;
  BlockGrid blocks;
  Box3i owned;
  VoxelBlock voxels;    // owned plus ghosts; empty in redistribution-only runs
  MinMaxOctree octree;  // of voxels, built once per run
  ValueRange values;    // of the voxels this rank read
};

// Generates (analytic volumes) or reads (files) only this rank's block and its ghost voxels, from
// options.volume_source (open_inputs; the volume is not opened again).
// Throws UserError for bad data (a NaN, a truncated stream), which only some ranks may meet.
RankScene build_scene(const Options& options, int rank, int ranks);

// The render settings of a run once the data's value range (over all ranks) is known: a file
// volume without --iso or --tf-range gets an isovalue and a transfer function fitted to it (the
// built-in function or a preset; a --tf file is used as written).
RenderSettings fit_render_settings(const Options& options, const ValueRange& data_range);

// What every frame of a run starts from, resolved once.
struct RunSetup {
  RankScene scene;        // this rank's block, read once
  ValueRange data_range;  // of every rank's voxels; empty in redistribution-only runs
  RenderSettings render;  // fit_render_settings of the options and data_range
  CameraSpec start;       // resolve_camera: the first frame's camera (before orbit or path)
};

// Collective: every rank builds its scene and the ranks agree on the data's range and the render
// settings fitted to it. A UserError on any rank (bad data, no memory for the block, a range the
// transfer function cannot hold) becomes an AgreedUserError on every rank.
RunSetup resolve_run(const Options& options, Communicator& comm);

}  // namespace deltacast
