// Partition invariance (DESIGN.md invariant 1) and counted bytes (invariant 5), under mpirun.
//
// Every rank runs the whole pipeline for a set of scenes, dense and with --sparse on; the root
// also renders each scene with the one-rank pipeline (a SerialCommunicator) and compares, and
// checks that the sparse frame is bit for bit the dense one. Every rank checks its own reported
// bytes against a count it makes from the rectangles (dense) and from the local images' pixels
// (sparse: the active pixels and their runs). One test per scene, its verdict collected from
// every rank (mpi_test_main.h).
#include <mpi.h>

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/camera.h"
#include "deltacast/collective.h"
#include "deltacast/frame_loop.h"
#include "deltacast/options.h"
#include "deltacast/ray_caster.h"
#include "deltacast/regions.h"
#include "deltacast/serial_communicator.h"
#include "deltacast/visibility.h"
#include "deltacast/wire_format.h"
#include "mpi_test_main.h"

namespace deltacast {
namespace {

struct Scene {
  std::string name;
  std::vector<std::string> args;
  float tolerance;  // max abs channel difference allowed against the one-rank frame
};

Options options_of(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  argv.push_back("--no-output");
  Options o = parse_options(static_cast<int>(argv.size()), argv.data()).options;
  open_inputs(o);
  return o;
}

// Max abs channel difference, and where it is.
float max_difference(const Image& a, const Image& b, int* worst_x, int* worst_y) {
  if (!(a.rect() == b.rect())) return 1e30f;
  float m = 0.0f;
  for (int y = a.rect().y0; y < a.rect().y1; ++y) {
    for (int x = a.rect().x0; x < a.rect().x1; ++x) {
      const Rgba& p = a.at(x, y);
      const Rgba& q = b.at(x, y);
      const float d = std::max(
          {std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b), std::abs(p.a - q.a)});
      if (d > m) {
        m = d;
        *worst_x = x;
        *worst_y = y;
      }
    }
  }
  return m;
}

float max_alpha(const Image& a) {
  float m = 0.0f;
  for (const Rgba& p : a.pixels()) m = std::max(m, p.a);
  return m;
}

// The wire bytes this rank must send: for every region another rank owns, the part of this
// rank's bounding rectangle inside it, if any, as header + 16 bytes per pixel.
std::uint64_t expected_bytes(const Rect& mine, const RegionGrid& grid,
                             const std::vector<int>& owner, int rank, WirePixelFormat format) {
  const std::uint64_t pixel_bytes = format == WirePixelFormat::Float32 ? 16
                                    : format == WirePixelFormat::Half  ? 8
                                                                       : 4;
  std::uint64_t bytes = 0;
  for (int r = 0; r < grid.count(); ++r) {
    if (owner[static_cast<std::size_t>(r)] == rank) continue;
    const Rect part = intersect(intersect(mine, grid.screen()), grid.rect(r));
    if (!part.empty()) {
      bytes += 32 + pixel_bytes * static_cast<std::uint64_t>(part.area());
    }
  }
  return bytes;
}

Rect hull(const Rect& a, const Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return Rect{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
              std::max(a.y1, b.y1)};
}

// A pixel is empty on the wire (sparse fragments leave it out) when all four channels come back
// +0: its bytes in the format are all zero, and no other value of any format decodes to +0.
bool empty_on_wire(const Rgba& p, WirePixelFormat format) {
  const Rgba q = wire_rounded(p, format);
  return std::bit_cast<std::uint32_t>(q.r) == 0 && std::bit_cast<std::uint32_t>(q.g) == 0 &&
         std::bit_cast<std::uint32_t>(q.b) == 0 && std::bit_cast<std::uint32_t>(q.a) == 0;
}

// The wire size of the fragment of `image` inside `r` (empty: nothing is sent). Dense: header and
// every pixel. Sparse, counted from the pixels: header, run pair count, a pair per run of active
// pixels plus one when `r` ends with an empty run, the active pixels.
std::uint64_t message_bytes(const Image& image, const Rect& r, WirePixelFormat format,
                            bool sparse) {
  if (r.empty()) return 0;
  const std::uint64_t pixel_bytes = wire_pixel_bytes(format);
  if (!sparse) return 32 + pixel_bytes * static_cast<std::uint64_t>(r.area());
  std::uint64_t active = 0, active_runs = 0;
  bool previous = false, last_empty = false;
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      const bool a = !empty_on_wire(image.at(x, y), format);
      active += a ? 1 : 0;
      active_runs += a && !previous ? 1 : 0;
      previous = a;
      last_empty = !a;
    }
  }
  return 32 + 4 + 8 * (active_runs + (last_empty ? 1 : 0)) + pixel_bytes * active;
}

// Bytes sent by each visibility position in binary swap or radix-k, counted from every position's
// local image as swap_composite.h describes the schemes: for binary swap the extra ranks' whole
// images to the rank in front, then (for both) rounds in which groups of k participants, 1, k1,
// k1 k2, ... apart, cut their common part into k strips across its longer side, the j-th from the
// front keeping the j-th, and each sends its bounding rectangle's pixels inside every other strip.
// The pixels are followed too (what a sparse message carries depends on them): each holder keeps
// its own pixels as they are and composites front to back what the others send, rounded by the
// wire.
std::vector<std::uint64_t> swap_bytes(const std::vector<Image>& local, const Rect& screen,
                                      const CompositeChoice& choice, WirePixelFormat format,
                                      bool sparse) {
  const std::size_t n = local.size();
  std::vector<std::uint64_t> bytes(n, 0);
  struct Holder {
    std::size_t position;
    Image held;  // rect: the holder's content rectangle
    Rect part;
  };
  const auto message = [&](const Image& held, const Rect& r) {
    return message_bytes(held, r, format, sparse);
  };
  // `pieces` front to back (image, the part of it that counts), composited into `rect`; piece
  // `own` is the holder's own, not rounded again.
  const auto merge = [&](const Rect& rect, const std::vector<std::pair<const Image*, Rect>>& pieces,
                         std::size_t own) {
    Image out(rect);
    for (std::size_t t = 0; t < pieces.size(); ++t) {
      const auto& [image, r] = pieces[t];
      for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
          const Rgba& p = image->at(x, y);
          out.at(x, y) = over(out.at(x, y), t == own ? p : wire_rounded(p, format));
        }
      }
    }
    return out;
  };
  std::vector<Holder> holders;
  std::vector<int> factors = resolved_composite(choice, static_cast<int>(n)).factors;
  const auto start = [&](std::size_t p) {
    const Rect r = intersect(local[p].rect(), screen);
    Image held(r);
    for (int y = r.y0; y < r.y1; ++y) {
      for (int x = r.x0; x < r.x1; ++x) held.at(x, y) = wire_rounded(local[p].at(x, y), format);
    }
    return held;
  };
  if (choice.scheme == CompositeScheme::BinarySwap) {
    std::size_t m = 1;
    while (2 * m <= n) m *= 2;
    factors.assign(static_cast<std::size_t>(std::countr_zero(m)), 2);
    for (std::size_t p = 0; p < n; ++p) {
      Image held = start(p);
      if (p < 2 * (n - m) && p % 2 == 1) {
        bytes[p] += message(held, held.rect());
        Holder& front = holders.back();
        front.held = merge(hull(front.held.rect(), held.rect()),
                           {{&front.held, front.held.rect()}, {&held, held.rect()}}, 0);
      } else {
        holders.push_back({p, std::move(held), screen});
      }
    }
  } else {
    for (std::size_t p = 0; p < n; ++p) holders.push_back({p, start(p), screen});
  }
  std::size_t stride = 1;
  for (const int factor : factors) {
    const auto k = static_cast<std::size_t>(factor);
    std::vector<Holder> next;
    for (std::size_t q = 0; q < holders.size(); ++q) {
      const std::size_t digit = (q / stride) % k, base = q - digit * stride;
      const Rect& d = holders[q].part;
      const bool x = d.width() >= d.height();
      const int length = x ? d.width() : d.height();
      const auto strip = [&](std::size_t t) {
        Rect r = d;
        const int lo = static_cast<int>(t * static_cast<std::size_t>(length) / k);
        const int hi = static_cast<int>((t + 1) * static_cast<std::size_t>(length) / k);
        (x ? r.x0 : r.y0) = (x ? d.x0 : d.y0) + lo;
        (x ? r.x1 : r.y1) = (x ? d.x0 : d.y0) + hi;
        return r;
      };
      Rect merged;
      std::vector<std::pair<const Image*, Rect>> pieces;
      for (std::size_t t = 0; t < k; ++t) {
        const Image& theirs = holders[base + t * stride].held;
        if (t != digit) {
          bytes[holders[q].position] +=
              message(holders[q].held, intersect(holders[q].held.rect(), strip(t)));
        }
        const Rect r = intersect(theirs.rect(), strip(digit));
        merged = hull(merged, r);
        pieces.emplace_back(&theirs, r);
      }
      next.push_back({holders[q].position, merge(merged, pieces, digit), strip(digit)});
    }
    holders = std::move(next);
    stride *= k;
  }
  return bytes;
}

// Every rank's local image, in rank order, on every rank.
std::vector<Image> all_local_images(const Image& mine) {
  int n = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  const Rect& m = mine.rect();
  const int rect[4] = {m.x0, m.y0, m.x1, m.y1};
  std::vector<int> rects(4 * static_cast<std::size_t>(n));
  MPI_Allgather(rect, 4, MPI_INT, rects.data(), 4, MPI_INT, MPI_COMM_WORLD);
  std::vector<Image> images;
  std::vector<int> counts, displs;
  int total = 0;
  for (std::size_t r = 0; r < static_cast<std::size_t>(n); ++r) {
    images.emplace_back(Rect{rects[4 * r], rects[4 * r + 1], rects[4 * r + 2], rects[4 * r + 3]});
    counts.push_back(4 * static_cast<int>(images.back().pixels().size()));
    displs.push_back(total);
    total += counts.back();
  }
  std::vector<float> all(static_cast<std::size_t>(total) + 1);
  std::vector<float> own(4 * mine.pixels().size() + 1);
  std::memcpy(own.data(), mine.pixels().data(), mine.pixels().size() * sizeof(Rgba));
  MPI_Allgatherv(own.data(), 4 * static_cast<int>(mine.pixels().size()), MPI_FLOAT, all.data(),
                 counts.data(), displs.data(), MPI_FLOAT, MPI_COMM_WORLD);
  for (std::size_t r = 0; r < images.size(); ++r) {
    for (std::size_t i = 0; i < images[r].pixels().size(); ++i) {
      const float* v = all.data() + displs[r] + 4 * i;
      images[r].pixels()[i] = Rgba{v[0], v[1], v[2], v[3]};
    }
  }
  return images;
}

// The bytes this rank must report for the frame of `options`, counted from the local images
// (every rank's, for the swap schemes).
std::uint64_t counted_bytes(Communicator& comm, const Options& options, FramePipeline& pipeline,
                            const Camera& camera, const Image& local) {
  const Rect rect =
      camera.bounding_rect(owned_world_box(pipeline.scene().grid, pipeline.scene().owned));
  const RegionGrid& grid = pipeline.regions();
  const bool sparse = options.sparse;
  if (options.composite.scheme == CompositeScheme::Direct) {
    const std::vector<int> owner =
        assign_regions(grid, comm.size(), options.assignment, options.seed);
    if (!sparse) return expected_bytes(rect, grid, owner, comm.rank(), options.wire_format);
    std::uint64_t bytes = 0;
    for (int r = 0; r < grid.count(); ++r) {
      if (owner[static_cast<std::size_t>(r)] == comm.rank()) continue;
      const Rect part = intersect(intersect(local.rect(), grid.screen()), grid.rect(r));
      bytes += message_bytes(local, part, options.wire_format, true);
    }
    // alltoallv sends every other rank the size of its sparse part first, 8 bytes each.
    if (options.exchange == ExchangeMethod::Alltoallv) {
      bytes += 8 * static_cast<std::uint64_t>(comm.size() - 1);
    }
    return bytes;
  }
  // Every rank's image and visibility position, then the count above for this rank's position.
  const std::vector<Image> all = all_local_images(local);
  const BlockGrid& blocks = pipeline.scene().blocks;
  const GridInfo& g = pipeline.scene().grid;
  const std::vector<int> position = visibility_rank(visibility_order(
      blocks.counts,
      clamp_eye_block(eye_slab(blocks, g, camera.ordering_eye(g.world_box())), blocks.counts)));
  std::vector<Image> by_position(static_cast<std::size_t>(comm.size()));
  for (std::size_t r = 0; r < by_position.size(); ++r) {
    by_position[static_cast<std::size_t>(position[r])] = all[r];
  }
  const std::vector<std::uint64_t> by_sender =
      swap_bytes(by_position, grid.screen(), options.composite, options.wire_format, sparse);
  return by_sender[static_cast<std::size_t>(position[static_cast<std::size_t>(comm.rank())])];
}

void check_scene(Communicator& comm, const Scene& scene) {
  const bool root = comm.rank() == kRoot;
  Options options = options_of(scene.args);
  validate_for_ranks(options, comm.size());
  // Keeps each rank's local image in the FrameResult (nothing is written: run_frames writes).
  options.dump_local_dir = "unused";
  FramePipeline pipeline(comm, options, resolve_run(options, comm));
  const Camera camera(pipeline.start_camera());
  const FrameResult result = pipeline.render(camera);
  // Bytes reported = bytes of the non-empty fragments, counted here from the rectangles.
  EXPECT_EQ(result.record.bytes_sent, counted_bytes(comm, options, pipeline, camera, result.local))
      << "dense: bytes reported against bytes counted";

  // The same frame with sparse fragments: bytes counted from the active pixels and their runs,
  // and the frame bit for bit the dense one.
  Options sparse_options = options;
  sparse_options.sparse = true;
  FramePipeline sparse_pipeline(comm, sparse_options, resolve_run(sparse_options, comm));
  const FrameResult sparse = sparse_pipeline.render(camera);
  EXPECT_EQ(sparse.record.bytes_sent,
            counted_bytes(comm, sparse_options, sparse_pipeline, camera, sparse.local))
      << "sparse: bytes reported against bytes counted";

  if (root) {
    const bool same = sparse.frame.rect() == result.frame.rect() &&
                      std::memcmp(sparse.frame.pixels().data(), result.frame.pixels().data(),
                                  result.frame.pixels().size() * sizeof(Rgba)) == 0;
    EXPECT_TRUE(same) << "the sparse frame differs from the dense one";
    SerialCommunicator serial;
    // The one-rank frame is direct's (radix-k's factors are for the rank count under test).
    Options one_rank = options;
    one_rank.composite = CompositeChoice{};
    FramePipeline one(serial, one_rank, resolve_run(one_rank, serial));
    const Image reference = one.render(camera).frame;
    int wx = 0, wy = 0;
    const float diff = max_difference(result.frame, reference, &wx, &wy);
    const float alpha = max_alpha(reference);
    const bool ok = diff <= scene.tolerance && alpha > 0.2f;
    std::printf(
        "[%s] %d ranks: max abs difference %.3g (allowed %.3g), max alpha %.3f, "
        "%llu bytes sent dense, %llu sparse (rank 0)\n",
        scene.name.c_str(), comm.size(), static_cast<double>(diff),
        static_cast<double>(scene.tolerance), static_cast<double>(alpha),
        static_cast<unsigned long long>(result.record.bytes_sent),
        static_cast<unsigned long long>(sparse.record.bytes_sent));
    EXPECT_LE(diff, scene.tolerance) << "the frame against the one-rank frame";
    EXPECT_GT(alpha, 0.2f) << "the one-rank frame is nearly empty";
    if (!ok) {
      if (diff < 1e29f) {
        const Rgba p = result.frame.at(wx, wy), q = reference.at(wx, wy);
        std::printf("  worst pixel (%d, %d): %g %g %g %g against %g %g %g %g\n", wx, wy,
                    static_cast<double>(p.r), static_cast<double>(p.g), static_cast<double>(p.b),
                    static_cast<double>(p.a), static_cast<double>(q.r), static_cast<double>(q.g),
                    static_cast<double>(q.b), static_cast<double>(q.a));
      }
    }
  }
}

// A blob and a ridge on a 23 x 17 x 29 lattice, as big-endian uint16 raw and as a float32 NRRD
// with spacings and an origin.
void write_test_volumes(const std::string& stem) {
  const int nx = 23, ny = 17, nz = 29;
  std::vector<float> v;
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        const float dx = static_cast<float>(x) - 11.0f, dy = static_cast<float>(y) - 8.0f,
                    dz = static_cast<float>(z) - 13.0f;
        const float blob = std::exp(-(dx * dx + dy * dy + dz * dz) / 40.0f);
        const float ridge = std::exp(-((dx - dz * 0.5f) * (dx - dz * 0.5f) + dy * dy) / 6.0f);
        v.push_back(60000.0f * std::max(blob, 0.8f * ridge));
      }
    }
  }
  std::FILE* raw = std::fopen((stem + ".raw").c_str(), "wb");
  for (float f : v) {
    const auto q = static_cast<std::uint16_t>(f);
    const unsigned char be[2] = {static_cast<unsigned char>(q >> 8),
                                 static_cast<unsigned char>(q & 0xff)};
    std::fwrite(be, 1, 2, raw);
  }
  std::fclose(raw);
  std::FILE* nrrd = std::fopen((stem + ".nrrd").c_str(), "wb");
  std::fprintf(nrrd,
               "NRRD0004\ntype: float\ndimension: 3\nsizes: %d %d %d\nspacings: 0.5 0.7 0.4\n"
               "space origin: (1,-2,0.5)\nendian: little\nencoding: raw\n\n",
               nx, ny, nz);
  std::fwrite(v.data(), sizeof(float), v.size(), nrrd);
  std::fclose(nrrd);
}

// The stem of the test volumes, which the root writes into a fresh temporary folder on the first
// call (collective: every rank makes it, in the same test).
std::string test_volume_stem() {
  static std::string stem;
  if (!stem.empty()) return stem;
  Communicator& comm = mpi_test::world();
  std::string folder(256, '\0');
  if (comm.rank() == kRoot) {
    std::string pattern = (std::filesystem::temp_directory_path() / "deltacast_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) pattern.clear();
    std::copy(pattern.begin(), pattern.end(), folder.begin());
  }
  comm.broadcast(std::as_writable_bytes(std::span<char>(folder.data(), folder.size())), kRoot);
  folder.resize(folder.find('\0'));
  stem = folder + "/volume";
  if (comm.rank() == kRoot && !folder.empty()) write_test_volumes(stem);
  comm.barrier();
  return stem;
}

// The scenes at `ranks` ranks, the file volumes at `stem` (their number does not depend on either).
std::vector<Scene> make_scenes(int ranks, const std::string& stem) {
  const std::vector<std::string> base{"--image", "72x64", "--region", "8"};
  // Exact frames: adaptive ray termination off, unless the scene sets it.
  const auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    if (std::find(a.begin(), a.end(), "--art") == a.end()) a.insert(a.end(), {"--art", "1"});
    if (std::find(a.begin(), a.end(), "--volume") == a.end()) {
      a.insert(a.end(), {"--volume", "gaussian:40"});
    }
    return a;
  };
  std::vector<Scene> scenes;
  for (const char* mode : {"iso", "dvr"}) {
    const std::string m = mode;
    scenes.push_back({m + " oblique perspective", with({"--mode", m}), 1e-5f});
    scenes.push_back({m + " orthographic",
                      with({"--mode", m, "--ortho", "1.3", "--eye", "1.9,-0.7,1.4"}), 1e-5f});
    scenes.push_back(
        {m + " eye inside the volume",
         with({"--mode", m, "--eye", "0.45,0.52,0.57", "--look-at", "0.7,0.3,0.2", "--fovy", "80"}),
         1e-5f});
    scenes.push_back({m + " non-cubic volume, blocks do not divide",
                      with({"--mode", m, "--volume", "gaussian:37x29x23", "--eye", "-1.2,1.6,2.2"}),
                      1e-5f});
    scenes.push_back({m + " p2p exchange, contiguous regions",
                      with({"--mode", m, "--exchange", "p2p", "--assign", "contiguous"}), 1e-5f});
    scenes.push_back({m + " alltoallv exchange, interleaved regions",
                      with({"--mode", m, "--exchange", "alltoallv", "--assign", "interleaved"}),
                      1e-5f});
  }
  // Shaded dvr lights each sample from the same global voxel reads whichever block takes it.
  scenes.push_back(
      {"dvr shaded, oblique perspective", with({"--mode", "dvr", "--shade", "on"}), 1e-5f});
  scenes.push_back({"dvr shaded, eye inside the volume, 2 threads",
                    with({"--mode", "dvr", "--shade", "on", "--eye", "0.45,0.52,0.57", "--look-at",
                          "0.7,0.3,0.2", "--fovy", "80", "--threads", "2"}),
                    1e-5f});
  scenes.push_back({"dvr shaded, non-cubic volume, orthographic, octree off",
                    with({"--mode", "dvr", "--shade", "on", "--volume", "gaussian:37x29x23",
                          "--ortho", "1.3", "--eye", "-1.2,1.6,2.2", "--octree", "off"}),
                    1e-5f});
  // Binary swap composites the same blocks in the same visibility order, in another grouping:
  // over() is associative, so only float rounding (and the wire format's, once per round)
  // separates its frame from the one-rank one.
  for (const char* mode : {"iso", "dvr"}) {
    const std::string m = mode;
    scenes.push_back({m + " binary swap, oblique perspective",
                      with({"--mode", m, "--composite", "binary-swap"}), 1e-5f});
    scenes.push_back({m + " binary swap, eye inside the volume",
                      with({"--mode", m, "--composite", "binary-swap", "--eye", "0.45,0.52,0.57",
                            "--look-at", "0.7,0.3,0.2", "--fovy", "80"}),
                      1e-5f});
    scenes.push_back({m + " binary swap, non-cubic volume, orthographic",
                      with({"--mode", m, "--composite", "binary-swap", "--volume",
                            "gaussian:37x29x23", "--ortho", "1.3", "--eye", "-1.2,1.6,2.2"}),
                      1e-5f});
  }
  // Radix-k with IceT's factors for the rank count, and with one group of every rank (one
  // round, direct send of n strips).
  for (const char* mode : {"iso", "dvr"}) {
    const std::string m = mode;
    scenes.push_back({m + " radix-k",
                      with({"--mode", m, "--composite", "radix-k", "--eye", "-1.2,1.6,2.2"}),
                      1e-5f});
  }
  const std::string one_round = ranks > 1 ? "radix-k:" + std::to_string(ranks) : "radix-k";
  scenes.push_back(
      {"dvr radix-k in one round, orthographic",
       with({"--mode", "dvr", "--composite", one_round, "--ortho", "1.3", "--eye", "1.9,-0.7,1.4"}),
       1e-5f});
  scenes.push_back({"dvr binary swap, half-float wire",
                    with({"--mode", "dvr", "--composite", "binary-swap", "--wire", "half"}),
                    1e-5f + 3.0f / 2048.0f});
  scenes.push_back({"iso octree off, 2 threads, half-float wire",
                    with({"--octree", "off", "--threads", "2", "--wire", "half"}),
                    1e-5f + 3.0f / 2048.0f});
  // With adaptive ray termination at T each image stops short of the exact one by at most
  // 1 - T per channel (colours are at most 1), so the two frames differ by at most 1 - T.
  scenes.push_back({"dvr with termination at 0.9",
                    with({"--mode", "dvr", "--art", "0.9", "--opacity-unit", "0.004"}),
                    0.1f + 1e-5f});
  scenes.push_back({"iso translucent surfaces with termination at 0.9",
                    with({"--surface-opacity", "0.6", "--art", "0.9"}), 0.1f + 1e-5f});
  for (const char* mode : {"iso", "dvr"}) {
    const std::string m = mode;
    scenes.push_back({m + " raw file, odd dims, anisotropic spacing",
                      with({"--mode", m, "--volume", stem + ".raw", "--dims", "23,17,29", "--type",
                            "uint16", "--endian", "big", "--spacing", "1,1.5,0.75"}),
                      1e-5f});
    scenes.push_back({m + " NRRD file", with({"--mode", m, "--volume", stem + ".nrrd"}), 1e-5f});
  }
  scenes.push_back(
      {"dvr shaded, raw file, anisotropic spacing",
       with({"--mode", "dvr", "--shade", "on", "--volume", stem + ".raw", "--dims", "23,17,29",
             "--type", "uint16", "--endian", "big", "--spacing", "1,1.5,0.75"}),
       1e-5f});
  return scenes;
}

class PartitionInvariance : public ::testing::TestWithParam<std::size_t> {};

TEST_P(PartitionInvariance, FrameMatchesOneRankAndBytesMatchTheirCount) {
  Communicator& comm = mpi_test::world();
  static const std::vector<Scene> scenes = make_scenes(comm.size(), test_volume_stem());
  const Scene& scene = scenes[GetParam()];
  SCOPED_TRACE(scene.name);
  check_scene(comm, scene);
}

// Test names from the scenes' own: letters and digits, the rest as underscores.
std::string scene_test_name(const ::testing::TestParamInfo<std::size_t>& param) {
  std::string name = make_scenes(1, "")[param.param].name;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Scenes, PartitionInvariance,
                         ::testing::Range<std::size_t>(0, make_scenes(1, "").size()),
                         scene_test_name);

}  // namespace
}  // namespace deltacast
