// Fuzz target: the whole option-and-file front end, as main() runs it before any work, then one
// frame where the run is small enough to render here.
//
// An input is a command line and small files:
//   one argument per line, up to the first line that starts with "--- ", where "@/" in an
//   argument stands for the folder the files are written to;
//   then, for each file, a line "--- NAME" (NAME of up to 32 characters a-z 0-9 . _ -) and the
//   file's bytes up to the next such line (the newline before it not included).
// The options are parsed (parse_options), their files read (open_inputs), checked for 4 ranks and
// then for the 1 rank that runs here (validate_for_ranks), and against the outputs
// (check_output_paths, which touches no file). A run of at most 24^3 voxels and 48x48 pixels is
// then set up and renders its first frame on one rank (the volume read, the transfer function
// fitted to the data, the step table, the camera), single-threaded and without the network hold.
// Every refusal must be a UserError; every rendered pixel must be finite.
//
// The replay build also checks the corpus's names: valid_* inputs must get through to the end
// (parsed, checked and, when small enough, rendered), bad_* inputs must be refused.
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "deltacast/camera.h"
#include "deltacast/check.h"
#include "deltacast/frame_loop.h"
#include "deltacast/options.h"
#include "deltacast/output_paths.h"
#include "deltacast/serial_communicator.h"
#include "fuzz_target.h"

namespace {

constexpr std::int64_t kMaxRenderVoxels = 24 * 24 * 24;
constexpr std::int64_t kMaxRenderPixels = 48 * 48;
constexpr std::size_t kMaxArguments = 64;
constexpr std::size_t kMaxFiles = 4;

int g_verdict = 0;  // 1 when the last input got through, 0 when it was refused

// The folder the inputs' files go to: one per process, emptied before each input, removed at exit.
const std::filesystem::path& work_folder() {
  static const std::filesystem::path folder = [] {
    std::string name = (std::filesystem::temp_directory_path() / "deltacast_fuzz.XXXXXX").string();
    DELTACAST_CHECK(::mkdtemp(name.data()) != nullptr);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(work_folder(), ec);
    });
    return std::filesystem::path(name);
  }();
  return folder;
}

bool is_file_name(std::string_view name) {
  if (name.empty() || name.size() > 32 || name == "." || name == "..") return false;
  for (const char c : name) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string expand(std::string_view arg) {
  std::string out;
  const std::string folder = work_folder().string() + "/";
  for (std::size_t i = 0; i < arg.size(); ++i) {
    if (arg[i] == '@' && i + 1 < arg.size() && arg[i + 1] == '/') {
      out += folder;
      ++i;
    } else {
      out += arg[i];
    }
  }
  return out;
}

// Splits the input into arguments and writes its files; false when it is not in the format.
bool unpack(std::string_view text, std::vector<std::string>* args) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(work_folder(), ec)) {
    std::filesystem::remove_all(entry.path(), ec);
  }
  std::size_t pos = 0;
  while (pos < text.size() && text.compare(pos, 4, "--- ") != 0) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    if (args->size() == kMaxArguments) return false;
    args->push_back(expand(text.substr(pos, nl - pos)));
    pos = nl + 1;
  }
  std::size_t files = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view name = text.substr(pos + 4, nl - pos - 4);
    if (!is_file_name(name) || ++files > kMaxFiles) return false;
    const std::size_t begin = std::min(nl + 1, text.size());
    std::size_t end = text.find("\n--- ", begin);
    const std::size_t next = end == std::string_view::npos ? text.size() : end + 1;
    if (end == std::string_view::npos) end = text.size();
    std::ofstream out(work_folder() / std::string(name), std::ios::binary);
    out.write(text.data() + begin, static_cast<std::streamsize>(end - begin));
    DELTACAST_CHECK(out.good());
    pos = next;
  }
  return true;
}

bool all_finite(const deltacast::Image& image) {
  for (const deltacast::Rgba& p : image.pixels()) {
    if (!(std::isfinite(p.r) && std::isfinite(p.g) && std::isfinite(p.b) && std::isfinite(p.a))) {
      return false;
    }
  }
  return true;
}

// Runs the front end on `args`; true when nothing refused them.
bool run(const std::vector<std::string>& args) {
  using namespace deltacast;
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  try {
    ParseResult parsed = parse_options(static_cast<int>(argv.size()), argv.data());
    if (parsed.exit_now) return true;
    Options& o = parsed.options;
    open_inputs(o);
    try {
      validate_for_ranks(o, 4);  // the checks that depend on the ranks, exercised at 4 as well
    } catch (const UserError&) {
    }
    validate_for_ranks(o, 1);
    check_output_paths(o, 1);
    const std::int64_t voxels = std::int64_t{o.dims.x} * o.dims.y * o.dims.z;
    const std::int64_t pixels = std::int64_t{o.camera.width_px} * o.camera.height_px;
    if (voxels > kMaxRenderVoxels || pixels > kMaxRenderPixels) return true;
    o.render.threads = 1;
    o.emulate_network = false;
    SerialCommunicator comm;
    FramePipeline pipeline(comm, o, resolve_run(o, comm));
    const Camera camera(frame_camera(o, pipeline.start_camera(), 0));
    const FrameResult frame = pipeline.render(camera);
    DELTACAST_CHECK(all_finite(frame.frame));
    return true;
  } catch (const UserError& e) {
    // For corpus work: DELTACAST_FUZZ_VERBOSE=1 shows why an input was refused.
    if (std::getenv("DELTACAST_FUZZ_VERBOSE") != nullptr) std::cerr << e.what() << "\n";
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> args;
  g_verdict = unpack(text, &args) && run(args) ? 1 : 0;
  return 0;
}

extern "C" int DeltacastFuzzLastVerdict() {
  return g_verdict;
}
