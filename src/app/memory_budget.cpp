#include "deltacast/memory_budget.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "deltacast/block_decomposition.h"
#include "deltacast/brick_need.h"
#include "deltacast/camera.h"
#include "deltacast/collective.h"
#include "deltacast/ray_caster.h"
#include "deltacast/regions.h"
#include "deltacast/scene.h"
#include "deltacast/wire_format.h"

namespace deltacast {

namespace {

constexpr std::uint64_t kNoLimit = std::numeric_limits<std::uint64_t>::max();
// Cameras looked at for the largest bounding rectangles: every frame up to this many, else this
// many spread evenly over the run.
constexpr int kCamerasSampled = 256;
// Octree nodes per voxel (4^3-voxel bricks and their parents, 8/7 of the bricks) times the bytes
// each node holds: its value range and the renderer's per-node skip tables.
constexpr double kOctreeBytesPerVoxel = 8.0 / 7.0 / 64.0 * 16.0;
constexpr std::uint64_t kRgbaBytes = 16;    // premultiplied RGBA float32
constexpr std::uint64_t kMaskBytesPx = 12;  // the contribution mask's near, far and sums per pixel

std::uint64_t u64(std::int64_t v) {
  return static_cast<std::uint64_t>(std::max<std::int64_t>(v, 0));
}

// The value of `key` (in kB) in a /proc file of "Key: value kB" lines, in bytes.
std::uint64_t proc_kb(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) {
      std::istringstream s(line.substr(key.size() + 1));
      std::uint64_t kb = 0;
      if (s >> kb) return kb * 1024;
    }
  }
  return kNoLimit;
}

std::uint64_t read_number(const std::string& path) {
  std::ifstream in(path);
  std::uint64_t v = 0;
  if (in >> v) return v;
  return kNoLimit;  // missing, unreadable or "max"
}

struct Limit {
  std::uint64_t bytes = kNoLimit;  // what is left of it
  std::string name;
};

// The process's own cgroup memory limit less its usage (v2, else v1), or none.
Limit cgroup_limit() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  Limit best;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    const auto second = line.find(':', colon + 1);
    if (colon == std::string::npos || second == std::string::npos) continue;
    const std::string controllers = line.substr(colon + 1, second - colon - 1);
    const std::string path = line.substr(second + 1);
    std::vector<std::array<std::string, 3>> candidates;  // limit file, usage file, name
    if (line.rfind("0::", 0) == 0) {
      for (const std::string& dir : {"/sys/fs/cgroup" + path, std::string("/sys/fs/cgroup")}) {
        candidates.push_back({dir + "/memory.max", dir + "/memory.current", "cgroup memory.max"});
      }
    } else if (controllers == "memory") {
      for (const std::string& dir :
           {"/sys/fs/cgroup/memory" + path, std::string("/sys/fs/cgroup/memory")}) {
        candidates.push_back({dir + "/memory.limit_in_bytes", dir + "/memory.usage_in_bytes",
                              "cgroup memory.limit_in_bytes"});
      }
    }
    for (const auto& [limit_file, usage_file, name] : candidates) {
      const std::uint64_t limit = read_number(limit_file);
      if (limit == kNoLimit || limit >= (std::uint64_t{1} << 62)) continue;  // none or unlimited
      const std::uint64_t used = std::min(read_number(usage_file), limit);
      if (limit - used < best.bytes) best = {limit - used, name};
      break;
    }
  }
  return best;
}

Limit address_space_limit() {
  struct rlimit r {};
  if (::getrlimit(RLIMIT_AS, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return {};
  const std::uint64_t limit = r.rlim_cur;
  const std::uint64_t mapped = proc_kb("/proc/self/status", "VmSize");
  if (mapped == kNoLimit) return {limit, "RLIMIT_AS"};
  return {mapped >= limit ? 0 : limit - mapped, "RLIMIT_AS"};
}

Limit machine_limit() {
  Limit l = cgroup_limit();
  const std::uint64_t available = proc_kb("/proc/meminfo", "MemAvailable");
  if (available < l.bytes) l = {available, "MemAvailable"};
  return l;
}

std::uint64_t machine_key() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) return 0;
  return std::hash<std::string>{}(host);
}

// A record every rank contributes, all u64 so that allgather needs no layout care.
struct Record {
  std::uint64_t block_bytes, image_bytes, own_left, machine_left, machine, own_name, machine_name;
};
const char* const kLimitNames[] = {"", "RLIMIT_AS", "cgroup memory.max",
                                   "cgroup memory.limit_in_bytes", "MemAvailable"};
std::uint64_t name_index(const std::string& name) {
  for (std::uint64_t i = 0; i < std::size(kLimitNames); ++i) {
    if (name == kLimitNames[i]) return i;
  }
  return 0;
}

std::string need_text(const Options& o, int rank, const Record& r) {
  return "rank " + std::to_string(rank) + " needs about " +
         memory_text(r.block_bytes + r.image_bytes) + " (block with ghosts and octree " +
         memory_text(r.block_bytes) + ", images and message buffers at --image " +
         std::to_string(o.camera.width_px) + "x" + std::to_string(o.camera.height_px) + " " +
         memory_text(r.image_bytes) + ")";
}

constexpr const char* kAdvice = ": give a smaller --image, more ranks or a smaller volume";

}  // namespace

std::string memory_text(std::uint64_t bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  char text[32];
  std::snprintf(text, sizeof text, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return text;
}

namespace {

// Bytes a receive buffer takes per pixel: the wire format's, or with --sparse the sparse bound's
// (a run pair per two pixels at most).
std::uint64_t receive_px_bytes(const Options& o) {
  return wire_pixel_bytes(o.wire_format) + (o.sparse ? 4 : 0);
}

// The largest round of --composite binary-swap or radix-k on one rank: what it holds going in,
// the pieces it packs, receives (buffers at their bound) and decodes, and what it merges into.
// The first round's part is the screen, and a fold round's receiver takes a whole local image
// (the largest of any block, since the visibility order picks the partner); a later round's part
// is the screen over the factors so far, its pieces an n-th of that each.
std::uint64_t swap_round_bytes(const Options& o, int ranks, std::uint64_t own_px,
                               std::uint64_t max_px, std::uint64_t screen_px) {
  const CompositeChoice c = resolved_composite(o.composite, ranks);
  std::vector<std::uint64_t> factors;
  bool fold = false;
  if (c.scheme == CompositeScheme::BinarySwap) {
    int m = 1;
    while (m <= ranks / 2) m *= 2;
    fold = m < ranks;
    for (int k = m; k > 1; k /= 2) factors.push_back(2);
  } else {
    for (int k : c.factors) factors.push_back(static_cast<std::uint64_t>(k));
  }
  const std::uint64_t wire = wire_pixel_bytes(o.wire_format), in = receive_px_bytes(o);
  // The fold: own image packed (sender) or the partner's received, decoded and merged.
  std::uint64_t worst = fold ? own_px * wire + max_px * (in + kRgbaBytes) +
                                   std::min(screen_px, own_px + max_px) * kRgbaBytes
                             : 0;
  std::uint64_t held = fold ? std::min(screen_px, own_px + max_px) : own_px;
  std::uint64_t part = screen_px;
  for (std::uint64_t k : factors) {
    const std::uint64_t piece = (part + k - 1) / k;
    const std::uint64_t others = (k - 1) * std::min(piece, max_px);
    const std::uint64_t round = held * kRgbaBytes + std::min(held, part) * wire +  // hold, pack
                                others * (in + kRgbaBytes) + piece * kRgbaBytes;   // take, merge
    worst = std::max(worst, round);
    held = piece;
    part = piece;
  }
  // The part gathered to rank 0, packed.
  return std::max(worst, held * (kRgbaBytes + wire));
}

// The bytes of block `b` with its ghosts and its octree.
std::uint64_t block_bytes(const Options& o, const BlockGrid& blocks, int b) {
  return static_cast<std::uint64_t>(
      static_cast<double>(blocks.stored(b, ghost_voxels(o.render)).count()) *
      (sizeof(float) + kOctreeBytesPerVoxel));
}

// The most the run's sampled cameras ask of one rank.
struct CameraNeeds {
  // The largest local rectangle of this rank, of all ranks' rectangles together (what the owners
  // receive, spread over them by the region assignment) and of any one rank.
  std::uint64_t own_px = 0, all_px = 0, max_px = 0;
  // --algorithm image: the bricks this rank's tiles may need at once (each with its octree), of
  // the bricks any sampled camera needs, and the tiles' fragments, by the conservative rectangles.
  std::uint64_t bricks_bytes = 0, ever_bytes = 0, fragments_px = 0;
};

// --algorithm image: the screen tiles of `rank`.
std::vector<Rect> rank_tiles(const Options& o, const CameraSpec& start, int rank, int ranks) {
  const RegionGrid regions =
      make_region_grid(start.width_px, start.height_px, region_side_px(o, ranks));
  const std::vector<int> owner = assign_regions(regions, ranks, o.assignment, o.seed);
  std::vector<Rect> tiles;
  for (const int region : regions_of(owner, rank)) tiles.push_back(regions.rect(region));
  return tiles;
}

CameraNeeds sample_cameras(const Options& o, const BlockGrid& blocks, int rank, int ranks) {
  CameraNeeds need;
  const CameraSpec start = resolve_camera(o, o.grid);
  const int cameras = std::min(o.frames, kCamerasSampled);
  const bool image = o.algorithm == Algorithm::Image;
  const std::vector<Rect> tiles = image ? rank_tiles(o, start, rank, ranks) : std::vector<Rect>{};
  std::uint64_t tiles_px = 0;
  for (const Rect& t : tiles) tiles_px += u64(t.area());
  std::vector<bool> ever(static_cast<std::size_t>(ranks), false);  // needed by a sampled camera
  for (int i = 0; i < cameras; ++i) {
    const int frame =
        cameras == o.frames
            ? i
            : static_cast<int>(static_cast<std::int64_t>(i) * (o.frames - 1) / (cameras - 1));
    std::optional<Camera> made;
    try {
      made.emplace(frame_camera(o, start, frame));
    } catch (const UserError&) {
      continue;  // a degenerate frame: the frame loop reports it
    }
    const Camera& camera = *made;
    std::uint64_t sum = 0;
    for (int b = 0; b < ranks; ++b) {
      const std::uint64_t px =
          u64(camera.bounding_rect(owned_world_box(o.grid, blocks.owned(b))).area());
      sum += px;
      need.max_px = std::max(need.max_px, px);
      if (b == rank) need.own_px = std::max(need.own_px, px);
    }
    need.all_px = std::max(need.all_px, sum);
    if (image) {
      const std::vector<int> bricks = bricks_by_rect(camera, o.grid, blocks, tiles);
      std::uint64_t bytes = 0;
      for (const int b : bricks) {
        if (b != rank) bytes += block_bytes(o, blocks, b);
        ever[static_cast<std::size_t>(b)] = b != rank;
      }
      need.bricks_bytes = std::max(need.bricks_bytes, bytes);
      need.fragments_px = std::max(need.fragments_px, tiles_px * bricks.size());
    }
  }
  for (int b = 0; b < ranks; ++b) {
    if (ever[static_cast<std::size_t>(b)]) need.ever_bytes += block_bytes(o, blocks, b);
  }
  return need;
}

// The images, fragments and messages of one rank's frame at its largest.
std::uint64_t frame_image_bytes(const Options& o, const CameraNeeds& c, int rank, int ranks) {
  const std::uint64_t screen_px = u64(std::int64_t{o.camera.width_px} * o.camera.height_px);
  const std::uint64_t wire = wire_pixel_bytes(o.wire_format);
  const std::uint64_t received_px = c.all_px / static_cast<std::uint64_t>(ranks);
  std::uint64_t images = 0;
  if (o.composite.scheme == CompositeScheme::Direct) {
    images = c.own_px * (kRgbaBytes + kMaskBytesPx + wire) +              // render and pack
             received_px * (receive_px_bytes(o) + kRgbaBytes) +           // receive and decode
             screen_px / static_cast<std::uint64_t>(ranks) * kRgbaBytes;  // composite
  } else {
    images = c.own_px * (kRgbaBytes + kMaskBytesPx) +
             swap_round_bytes(o, ranks, c.own_px, c.max_px, screen_px);
  }
  if (!o.dump_local_dir.empty()) images += c.own_px * 8;  // the local EXR's half copy
  if (o.algorithm == Algorithm::Image) {
    images += c.fragments_px * (kRgbaBytes + kMaskBytesPx);  // the tiles' fragments
  }
  if (rank == kRoot && !o.redistribution_only) {
    images += screen_px * (kRgbaBytes + receive_px_bytes(o));  // the frame and its wire buffer
    if (!o.no_output && o.exr_type == ExrPixelType::Half) images += screen_px * 8;
    if (!o.no_output && !o.png.empty()) images += screen_px * 3;
  }
  return images;
}

}  // namespace

MemoryNeed estimate_rank_memory(const Options& o, int rank, int ranks) {
  MemoryNeed need;
  const BlockGrid blocks =
      make_block_grid(o.grid.dims, o.blocks.value_or(default_block_counts(o.grid.dims, ranks)));
  if (!o.redistribution_only) need.block_bytes = block_bytes(o, blocks, rank);
  const CameraNeeds cameras = sample_cameras(o, blocks, rank, ranks);
  if (o.algorithm == Algorithm::Image) {
    // The frame's bricks and those the cache keeps from earlier frames, which are bricks some
    // frame needed.
    need.block_bytes += std::min(cameras.bricks_bytes + o.cache_bytes, cameras.ever_bytes);
  }
  need.image_bytes = frame_image_bytes(o, cameras, rank, ranks);
  return need;
}

std::string check_memory(Communicator& comm, const Options& o) {
  const MemoryNeed need = estimate_rank_memory(o, comm.rank(), comm.size());
  const Limit own = address_space_limit();
  const Limit machine = machine_limit();
  const Record mine{need.block_bytes,        need.image_bytes, own.bytes,
                    machine.bytes,           machine_key(),    name_index(own.name),
                    name_index(machine.name)};
  const std::vector<std::byte> bytes =
      comm.allgather(std::as_bytes(std::span<const Record>(&mine, 1)));
  std::vector<Record> all(static_cast<std::size_t>(comm.size()));
  std::memcpy(all.data(), bytes.data(), bytes.size());

  // The same verdict on every rank, from the same records.
  struct Machine {
    std::uint64_t need = 0, left = kNoLimit, name = 0;
    int ranks = 0, largest = -1;
  };
  std::map<std::uint64_t, Machine> machines;
  for (int r = 0; r < comm.size(); ++r) {
    const Record& rec = all[static_cast<std::size_t>(r)];
    const std::uint64_t total = rec.block_bytes + rec.image_bytes;
    if (total > rec.own_left) {
      return "not enough memory: " + need_text(o, r, rec) + ", but " + kLimitNames[rec.own_name] +
             " leaves it " + memory_text(rec.own_left) + kAdvice;
    }
    Machine& m = machines[rec.machine];
    m.need += total;
    ++m.ranks;
    if (rec.machine_left < m.left) {
      m.left = rec.machine_left;
      m.name = rec.machine_name;
    }
    if (m.largest < 0 || total > all[static_cast<std::size_t>(m.largest)].block_bytes +
                                     all[static_cast<std::size_t>(m.largest)].image_bytes) {
      m.largest = r;
    }
  }
  for (const auto& [key, m] : machines) {
    if (m.need > m.left) {
      const Record& big = all[static_cast<std::size_t>(m.largest)];
      const std::string limit = std::string(kLimitNames[m.name]) + " is " + memory_text(m.left);
      if (m.ranks == 1) {
        return "not enough memory: " + need_text(o, m.largest, big) + ", but " + limit + kAdvice;
      }
      return "not enough memory: the " + std::to_string(m.ranks) +
             " ranks on one machine need about " + memory_text(m.need) + " together, but " + limit +
             "; the largest, " + need_text(o, m.largest, big) + kAdvice;
    }
  }
  return {};
}

}  // namespace deltacast
