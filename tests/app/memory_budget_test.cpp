// The memory estimate of a rank and the check against the limits it runs under.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <string>

#include "deltacast/block_decomposition.h"
#include "deltacast/camera.h"
#include "deltacast/collective.h"
#include "deltacast/memory_budget.h"
#include "deltacast/options.h"
#include "deltacast/ray_caster.h"
#include "deltacast/scene.h"
#include "deltacast/serial_communicator.h"

namespace deltacast {
namespace {

Options options_for(int size, int width, int height) {
  Options o;
  o.grid = unit_cube_grid(glm::ivec3(size));
  o.dims = o.grid.dims;
  o.camera.width_px = width;
  o.camera.height_px = height;
  return o;
}

TEST(MemoryBudget, BlockIsItsStoredVoxelsAsFloatPlusTheOctree) {
  const Options o = options_for(64, 16, 16);
  const BlockGrid blocks = make_block_grid(o.dims, default_block_counts(o.dims, 8));
  const auto stored = static_cast<std::uint64_t>(blocks.stored(3, ghost_voxels(o.render)).count());
  const MemoryNeed need = estimate_rank_memory(o, 3, 8);
  EXPECT_GE(need.block_bytes, stored * 4);
  EXPECT_LE(need.block_bytes, stored * 5);  // the octree adds well under a byte per voxel
}

// Image partition holds the bricks its tiles need besides its own block, and what the cache
// keeps of the bricks some frame needs.
TEST(MemoryBudget, ImagePartitionAddsTheBricksAndTheCache) {
  Options o = options_for(64, 128, 128);
  const int ranks = 8;
  const BlockGrid blocks = make_block_grid(o.dims, default_block_counts(o.dims, ranks));
  std::uint64_t others = 0;
  for (int b = 1; b < ranks; ++b) {
    others += static_cast<std::uint64_t>(blocks.stored(b, ghost_voxels(o.render)).count()) * 4;
  }
  o.frames = 36;
  o.orbit_deg = 10.0f;
  o.assignment = Assignment::Contiguous;
  const MemoryNeed object = estimate_rank_memory(o, 0, ranks);
  o.algorithm = Algorithm::Image;
  const MemoryNeed none = estimate_rank_memory(o, 0, ranks);
  EXPECT_GT(none.block_bytes, object.block_bytes);
  EXPECT_LE(none.block_bytes, object.block_bytes + others * 5 / 4);
  o.cache_bytes = 1ull << 40;
  const MemoryNeed whole = estimate_rank_memory(o, 0, ranks);
  EXPECT_GT(whole.block_bytes, none.block_bytes);
  EXPECT_LE(whole.block_bytes, object.block_bytes + others * 5 / 4);
}

TEST(MemoryBudget, ImagesGrowWithThePixelsAndTheRootHoldsTheFrame) {
  const Options small = options_for(32, 256, 256);
  const Options large = options_for(32, 1024, 1024);
  const MemoryNeed a = estimate_rank_memory(small, 0, 1);
  const MemoryNeed b = estimate_rank_memory(large, 0, 1);
  EXPECT_EQ(a.block_bytes, b.block_bytes);
  EXPECT_GT(b.image_bytes, 10 * a.image_bytes);
  // The gathered frame alone is 16 bytes per pixel at the root.
  EXPECT_GE(b.image_bytes, 1024u * 1024u * 16u);
  EXPECT_LT(estimate_rank_memory(large, 1, 2).image_bytes,
            estimate_rank_memory(large, 0, 2).image_bytes);
}

TEST(MemoryBudget, SwapFoldRoundTakesAWholeLocalImage) {
  // At 3 ranks binary swap folds one rank's whole image into another's first; a non-root rank's
  // estimate then holds at least the largest local image received (16 bytes a pixel on the
  // float32 wire, 16 decoded) beside its own, and sparse receive buffers are larger.
  Options o = options_for(64, 512, 512);
  const Camera camera(resolve_camera(o, o.grid));
  const BlockGrid blocks = make_block_grid(o.dims, default_block_counts(o.dims, 3));
  std::uint64_t largest = 0;
  for (int b = 0; b < 3; ++b) {
    largest = std::max(largest,
                       static_cast<std::uint64_t>(
                           camera.bounding_rect(owned_world_box(o.grid, blocks.owned(b))).area()));
  }
  ASSERT_GT(largest, 10000u);
  const std::uint64_t direct = estimate_rank_memory(o, 1, 3).image_bytes;
  o.composite = parse_composite_choice("binary-swap");
  const std::uint64_t swap = estimate_rank_memory(o, 1, 3).image_bytes;
  EXPECT_GE(swap, largest * 32);
  EXPECT_GT(swap, direct);
  o.sparse = true;
  EXPECT_GT(estimate_rank_memory(o, 1, 3).image_bytes, swap);
  // Radix-k's one round of 3 takes two pieces of a third of the screen at most.
  o.sparse = false;
  o.composite = parse_composite_choice("radix-k");
  EXPECT_LE(estimate_rank_memory(o, 1, 3).image_bytes, swap + 2 * 512u * 512u / 3 * 32);
}

TEST(MemoryBudget, TextRoundsToTheLargestUnit) {
  EXPECT_EQ(memory_text(512), "512 bytes");
  EXPECT_EQ(memory_text(3 * 1024 * 1024 / 2), "1.5 MiB");
  EXPECT_EQ(memory_text(std::uint64_t{5} << 30), "5.0 GiB");
}

TEST(MemoryBudget, SmallRunFitsAndAnAddressSpaceLimitIsNamed) {
  SerialCommunicator comm;
  EXPECT_EQ(check_memory(comm, options_for(32, 64, 64)), "");
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer has reserved terabytes of shadow address space already, so no limit the
  // test could set would leave the process able to allocate; the plain build checks the limit.
  GTEST_SKIP() << "RLIMIT_AS cannot be tightened under AddressSanitizer";
#endif

  struct rlimit saved {};
  ASSERT_EQ(::getrlimit(RLIMIT_AS, &saved), 0);
  struct rlimit tight = saved;
  tight.rlim_cur = std::uint64_t{4} << 30;  // 4 GiB of address space, 16 GiB asked for below
  ASSERT_EQ(::setrlimit(RLIMIT_AS, &tight), 0);
  const std::string message = check_memory(comm, options_for(32, 32768, 8192));
  ASSERT_EQ(::setrlimit(RLIMIT_AS, &saved), 0);
  EXPECT_NE(message.find("not enough memory: rank 0 needs about"), std::string::npos) << message;
  EXPECT_NE(message.find("RLIMIT_AS leaves it"), std::string::npos) << message;
  EXPECT_NE(message.find("--image 32768x8192"), std::string::npos) << message;
}

}  // namespace
}  // namespace deltacast
