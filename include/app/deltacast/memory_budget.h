// Each rank's memory, estimated before any is allocated, against the limits it runs under.
//
// The estimate counts the buffers that grow with the input: the stored block (owned voxels and
// ghosts, float32) with its min/max octree and per-node tables, and per frame the local image
// (the block's bounding rectangle on screen, largest over the run's cameras), its contribution
// mask, the packed fragments sent, the fragments received for the rank's regions (every block's
// rectangle shared out over the ranks), the composited regions (with binary swap or radix-k
// instead: the largest round, a fold round taking the largest local image whole) and, on rank 0,
// the gathered frame, its wire buffer and the EXR/PNG conversions. With --algorithm image, also
// the bricks (with their octrees) the rank's tiles may need at once by the blocks' bounding
// rectangles, the bricks --cache may keep besides (at most those the sampled cameras' tiles
// need), and the tiles' fragments. The process's fixed part (code, the MPI library) is already in
// use when the limits are read, so the limits are what is left of them.
//
// Limits: RLIMIT_AS (address space, per process, less what is mapped now); and, shared by the
// ranks of one machine, the cgroup memory limit (v2 memory.max or v1 memory.limit_in_bytes, less
// the cgroup's usage) and MemAvailable of /proc/meminfo, against the sum of those ranks' needs.
#pragma once

#include <cstdint>
#include <string>

#include "deltacast/communicator.h"
#include "deltacast/options.h"

namespace deltacast {

struct MemoryNeed {
  std::uint64_t block_bytes = 0;  // voxels with ghosts, octree and node tables
  std::uint64_t image_bytes = 0;  // images, masks and message buffers of one frame
  std::uint64_t total() const { return block_bytes + image_bytes; }
};

// Pure: rank `rank` of `ranks` under `options` (already checked by validate_for_ranks).
MemoryNeed estimate_rank_memory(const Options& options, int rank, int ranks);

// "1.5 GiB", "320 MiB", "12 KiB": for messages.
std::string memory_text(std::uint64_t bytes);

// Collective. Every rank estimates its need and reads its limits; returns, on every rank alike,
// an empty string when every rank fits, else one line naming the need and the limit.
std::string check_memory(Communicator& comm, const Options& options);

}  // namespace deltacast
