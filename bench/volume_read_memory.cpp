// Peak memory of reading one block of a large volume file, against reading all of it.
//
// Not a Google Benchmark: it writes (or reuses) a SIZE^3 float32 raw file, then reads the whole
// volume and each stored block (owned voxels plus ghosts) of a BX,BY,BZ decomposition, each in a
// child process of its own, and prints every child's peak resident set (getrusage ru_maxrss via
// wait4). A fresh process per read is needed because ru_maxrss is a high-water mark. With
// --gzip the same data go into a gzip NRRD too, and its blocks are measured the same way.
//
//   volume_read_memory [--size 512] [--blocks 2,2,2] [--ghost 3] [--dir /tmp] [--gzip] [--keep]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "deltacast/block_decomposition.h"
#include "deltacast/check.h"
#include "deltacast/nrrd.h"
#include "deltacast/raw_reader.h"
#include "deltacast/volume_source.h"

namespace {

using deltacast::Box3i;

struct Args {
  int size = 512;
  glm::ivec3 blocks{2, 2, 2};
  int ghost = 3;
  std::string dir = "/tmp";
  bool gzip = false;
  bool keep = false;
};

// One z-slab of the test volume at a time, so the writer stays small.
std::vector<float> slab(int n, int z) {
  std::vector<float> v(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      v[static_cast<std::size_t>(y * n + x)] = static_cast<float>((x + 2 * y + 3 * z) % 1000);
    }
  }
  return v;
}

void write_raw(const std::string& path, int n) {
  std::ofstream out(path, std::ios::binary);
  for (int z = 0; z < n; ++z) {
    const auto v = slab(n, z);
    out.write(reinterpret_cast<const char*>(v.data()),
              static_cast<std::streamsize>(v.size() * sizeof(float)));
  }
  if (!out) throw deltacast::UserError(path + ": cannot write the test volume");
}

void write_gzip_nrrd(const std::string& path, int n) {
  const std::string endian =
      deltacast::native_byte_order() == deltacast::ByteOrder::Little ? "little" : "big";
  {
    std::ofstream head(path, std::ios::binary);
    head << "NRRD0004\ntype: float\ndimension: 3\nsizes: " << n << " " << n << " " << n
         << "\nendian: " << endian << "\nencoding: gzip\n\n";
  }
  gzFile gz = gzopen(path.c_str(), "ab1");
  if (!gz) throw deltacast::UserError(path + ": cannot write the gzip test volume");
  for (int z = 0; z < n; ++z) {
    const auto v = slab(n, z);
    gzwrite(gz, v.data(), static_cast<unsigned>(v.size() * sizeof(float)));
  }
  gzclose(gz);
}

struct Measurement {
  long peak_rss_kib = 0;
  double seconds = 0;
};

// Runs `work` in a child process and returns the child's peak resident set.
Measurement in_child(const std::function<void()>& work) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw deltacast::UserError(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    try {
      work();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      _exit(1);
    }
    _exit(0);
  }
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw deltacast::UserError("a measuring child failed");
  }
  const auto t1 = std::chrono::steady_clock::now();
  return {usage.ru_maxrss, std::chrono::duration<double>(t1 - t0).count()};
}

double mib(double bytes) {
  return bytes / (1024.0 * 1024.0);
}

void measure(const std::string& label,
             const std::function<std::unique_ptr<deltacast::VolumeSource>()>& open, const Args& a) {
  const glm::ivec3 dims(a.size);
  const deltacast::BlockGrid grid = deltacast::make_block_grid(dims, a.blocks);
  const double volume_mib = mib(static_cast<double>(grid.dims.x) * grid.dims.y * grid.dims.z * 4.0);
  std::printf("\n%s: %dx%dx%d float32 (%.0f MiB), blocks %dx%dx%d, ghost %d\n", label.c_str(),
              dims.x, dims.y, dims.z, volume_mib, a.blocks.x, a.blocks.y, a.blocks.z, a.ghost);
  std::printf("%-10s %-30s %12s %14s %10s %8s\n", "read", "box [lo, hi)", "box MiB", "peak RSS MiB",
              "vs whole", "s");

  const Measurement baseline = in_child([&] { (void)open(); });
  std::printf("%-10s %-30s %12s %14.1f %10s %8.2f\n", "open only", "-", "0",
              static_cast<double>(baseline.peak_rss_kib) / 1024.0, "", baseline.seconds);

  const auto read = [&](const Box3i& box) {
    return in_child([&] {
      const auto source = open();
      const auto values = source->read_box(box);
      const deltacast::ValueRange r = deltacast::value_range(values);
      DELTACAST_CHECK(!r.empty());
    });
  };
  const Box3i whole{glm::ivec3(0), dims};
  const Measurement all = read(whole);
  const auto row = [&](const std::string& what, const Box3i& box, const Measurement& m) {
    char range[64];
    std::snprintf(range, sizeof range, "(%d,%d,%d)-(%d,%d,%d)", box.lo.x, box.lo.y, box.lo.z,
                  box.hi.x, box.hi.y, box.hi.z);
    std::printf("%-10s %-30s %12.1f %14.1f %9.1f%% %8.2f\n", what.c_str(), range,
                mib(static_cast<double>(box.count()) * 4.0),
                static_cast<double>(m.peak_rss_kib) / 1024.0,
                100.0 * static_cast<double>(m.peak_rss_kib) / static_cast<double>(all.peak_rss_kib),
                m.seconds);
  };
  row("whole", whole, all);
  for (int b = 0; b < grid.block_count(); ++b) {
    const Box3i box = grid.stored(b, a.ghost);
    row("block " + std::to_string(b), box, read(box));
  }
  std::fflush(stdout);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw deltacast::UserError(k + " needs a value");
      return argv[++i];
    };
    if (k == "--size") {
      a.size = std::stoi(value());
    } else if (k == "--blocks") {
      a.blocks = deltacast::parse_raw_dims(value());
    } else if (k == "--ghost") {
      a.ghost = std::stoi(value());
    } else if (k == "--dir") {
      a.dir = value();
    } else if (k == "--gzip") {
      a.gzip = true;
    } else if (k == "--keep") {
      a.keep = true;
    } else {
      throw deltacast::UserError(
          "unknown option " + k +
          "; accepted: --size N --blocks BX,BY,BZ --ghost G --dir DIR --gzip --keep");
    }
  }
  if (a.size < 1 || a.size > 4096 || a.ghost < 0) {
    throw deltacast::UserError("--size must be 1..4096 and --ghost 0 or more");
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    const std::string raw = a.dir + "/deltacast_read_memory_" + std::to_string(a.size) + ".raw";
    const auto want = static_cast<std::uintmax_t>(a.size) * static_cast<std::uintmax_t>(a.size) *
                      static_cast<std::uintmax_t>(a.size) * 4u;
    if (!std::filesystem::exists(raw) || std::filesystem::file_size(raw) != want) {
      std::printf("writing %s ...\n", raw.c_str());
      write_raw(raw, a.size);
    }
    deltacast::RawSpec spec;
    spec.dims = glm::ivec3(a.size);
    spec.type = deltacast::ScalarType::Float32;
    spec.byte_order = deltacast::native_byte_order();
    measure(
        "raw " + raw, [&] { return deltacast::open_raw_volume(raw, spec); }, a);

    std::string nrrd;
    if (a.gzip) {
      nrrd = a.dir + "/deltacast_read_memory_" + std::to_string(a.size) + ".nrrd";
      if (!std::filesystem::exists(nrrd)) {
        std::printf("writing %s ...\n", nrrd.c_str());
        write_gzip_nrrd(nrrd, a.size);
      }
      measure(
          "gzip NRRD " + nrrd, [&] { return deltacast::open_nrrd_volume(nrrd); }, a);
    }
    if (!a.keep) {
      std::filesystem::remove(raw);
      if (!nrrd.empty()) std::filesystem::remove(nrrd);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "volume_read_memory: %s\n", e.what());
    return 1;
  }
}
