#include "deltacast/gather.h"

#include <string>

#include "deltacast/wire_format.h"

namespace deltacast {

std::vector<std::byte> gather_parts(Communicator& comm, std::span<const std::byte> mine,
                                    const std::vector<std::size_t>& sizes_at_root, int root,
                                    bool at_most) {
  if (!at_most) return comm.gatherv(mine, sizes_at_root, root);
  const bool is_root = comm.rank() == root;
  std::vector<SendBuffer> sends;
  std::vector<ReceiveSpec> receives;
  if (is_root) {
    DELTACAST_CHECK_EQ(sizes_at_root.size(), static_cast<std::size_t>(comm.size()));
    for (int r = 0; r < comm.size(); ++r) {
      const std::size_t bound = sizes_at_root[static_cast<std::size_t>(r)];
      if (r != root && bound > 0) receives.push_back(ReceiveSpec{r, bound, true});
    }
  } else if (!mine.empty()) {
    sends.push_back(SendBuffer{root, mine});
  }
  const std::vector<std::vector<std::byte>> got = comm.exchange(sends, receives);
  if (!is_root) return {};
  std::vector<std::byte> all;
  std::size_t next = 0;
  for (int r = 0; r < comm.size(); ++r) {
    if (r == root) {
      DELTACAST_CHECK_LE(mine.size(), sizes_at_root[static_cast<std::size_t>(r)]);
      all.insert(all.end(), mine.begin(), mine.end());
    } else if (next < receives.size() && receives[next].source == r) {
      all.insert(all.end(), got[next].begin(), got[next].end());
      ++next;
    }
  }
  return all;
}

Image gather(Communicator& comm, const RegionGrid& grid, const std::vector<int>& owner,
             const std::vector<Image>& my_region_images, int root, WirePixelFormat format,
             FragmentEncoding encoding) {
  DELTACAST_CHECK_EQ(owner.size(), static_cast<std::size_t>(grid.count()));
  const bool is_root = comm.rank() == root;
  const std::vector<int> mine = regions_of(owner, comm.rank());
  DELTACAST_CHECK_EQ(my_region_images.size(), mine.size());
  for (std::size_t i = 0; i < mine.size(); ++i) {
    DELTACAST_CHECK(my_region_images[i].rect() == grid.rect(mine[i]));
  }

  // The root's own regions go into the frame as they would arrive, without a wire round trip.
  std::vector<std::byte> bytes;
  if (!is_root) {
    for (std::size_t i = 0; i < mine.size(); ++i) {
      append_fragment(bytes, kCompositedBlock, mine[i], my_region_images[i], grid.rect(mine[i]),
                      format, encoding);
    }
  }
  std::vector<std::size_t> counts;
  if (is_root) {
    counts.assign(static_cast<std::size_t>(comm.size()), 0);
    for (int region = 0; region < grid.count(); ++region) {
      const int o = owner[static_cast<std::size_t>(region)];
      DELTACAST_CHECK(o >= 0 && o < comm.size());
      if (o != root) {
        counts[static_cast<std::size_t>(o)] +=
            fragment_max_bytes(grid.rect(region), format, encoding);
      }
    }
  }
  const std::vector<std::byte> all =
      gather_parts(comm, bytes, counts, root, encoding == FragmentEncoding::Sparse);
  if (!is_root) return Image{};

  Image frame(grid.screen());
  for (std::size_t i = 0; i < mine.size(); ++i) {
    copy_wire_rounded(my_region_images[i], grid.rect(mine[i]), format, frame);
  }
  // Parts arrive in rank order, each rank's regions ascending: the same walk as regions_of.
  const std::vector<Fragment> regions = decode_fragments(all, format);
  std::vector<int> expected;
  for (int rank = 0; rank < comm.size(); ++rank) {
    if (rank == root) continue;
    for (int region : regions_of(owner, rank)) expected.push_back(region);
  }
  DELTACAST_CHECK_EQ(regions.size(), expected.size());
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const Fragment& f = regions[i];
    if (f.block != kCompositedBlock || f.region != expected[i] ||
        !(f.image.rect() == grid.rect(f.region))) {
      throw InternalError("gather: region " + std::to_string(f.region) + " arrived where region " +
                          std::to_string(expected[i]) + " was expected");
    }
    // Decoded, so already in the wire's values: a copy.
    copy_wire_rounded(f.image, f.image.rect(), WirePixelFormat::Float32, frame);
  }
  return frame;
}

}  // namespace deltacast
