#include "deltacast/output_paths.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <utility>

#include "deltacast/check.h"
#include "deltacast/input_file.h"
#include "deltacast/volume_spec.h"

namespace deltacast {

namespace fs = std::filesystem;

namespace {

using FileId = std::pair<dev_t, ino_t>;

struct Output {
  std::string option;  // "--output", or "--png (frame 3)"
  std::string path;
};

std::optional<struct stat> lstat_of(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return std::nullopt;
  return st;
}

// The absolute path with every folder that exists resolved (links included), `.` and `..` gone.
std::string normalised(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  if (ec) return fs::path(path).lexically_normal().string();
  fs::path p = fs::weakly_canonical(absolute.parent_path(), ec);
  if (ec) p = absolute.parent_path().lexically_normal();
  return (p / absolute.filename()).string();
}

// NAME_MAX of the file system that will hold `path` (that of the deepest folder that exists).
std::size_t name_max_for(const std::string& path) {
  std::error_code ec;
  fs::path dir = fs::path(path).parent_path();
  while (!dir.empty() && !fs::exists(dir, ec)) dir = dir.parent_path();
  if (dir.empty()) dir = ".";
  const long n = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  return n > 0 ? static_cast<std::size_t>(n) : 255;
}

void check_name(const Output& out, std::size_t name_max) {
  const std::string name = fs::path(out.path).filename().string();
  if (name.empty() || name == "." || name == "..") {
    throw UserError(out.option + " " + out.path + " names a folder: give a file name");
  }
  if (name.size() > name_max) {
    throw UserError(out.option + " " + out.path + ": the file name is " +
                    std::to_string(name.size()) + " bytes, more than the " +
                    std::to_string(name_max) + " this file system allows: give a shorter name");
  }
}

void check_pattern_folder(const std::string& option, const std::string& pattern) {
  const auto slash = pattern.find_last_of('/');
  if (slash != std::string::npos && pattern.find('%') < slash) {
    throw UserError(option + " " + pattern +
                    " has its frame number in the folder part: put %d or %04d in the file name "
                    "only, so that one folder holds every frame");
  }
}

// "frame.NNNN.rank.RRRR.exr" of this run's frames and ranks (see dump_local_path).
bool is_dump_name(const std::string& name, int frames, int ranks) {
  int frame = -1, rank = -1;
  char tail = 0;
  if (std::sscanf(name.c_str(), "frame.%d.rank.%d.ex%c", &frame, &rank, &tail) != 3) return false;
  if (frame < 0 || frame >= frames || rank < 0 || rank >= ranks) return false;
  return fs::path(dump_local_path("", frame, rank)).filename().string() == name;
}

[[noreturn]] void refuse_existing(const Output& out, const std::string& other) {
  throw UserError(out.path + " exists: give --overwrite to replace it, or " + other);
}

}  // namespace

std::vector<NamedPath> input_files(const Options& o) {
  std::vector<NamedPath> in;
  if (!names_gaussian_volume(o.volume)) {
    in.push_back({"--volume", o.volume});
    if (!o.volume_data_path.empty() && o.volume_data_path != o.volume) {
      in.push_back({"the data file of --volume " + o.volume + ",", o.volume_data_path});
    }
  }
  if (!o.sources_path.empty()) in.push_back({"--sources", o.sources_path});
  if (!o.camera_path_file.empty()) in.push_back({"--camera-path", o.camera_path_file});
  if (o.tf_source == TfSource::File) in.push_back({"--tf", o.tf_path});
  if (o.node.name != "host" && o.node.name != "i860") in.push_back({"--node", o.node.name});
  return in;
}

namespace {

[[noreturn]] void refuse_non_regular(const Output& out, const struct stat& st) {
  throw UserError(out.option + " " + out.path + " exists and is " + file_kind_name(st.st_mode) +
                  ": deltacast only replaces regular files, whole, and never writes through "
                  "links or into devices; give another name");
}

// The run's image files (every frame's) and report.
std::vector<Output> outputs_of(const Options& o) {
  std::vector<Output> outputs;
  const bool images = !o.no_output && !o.redistribution_only;
  const auto add_frames = [&](const char* option, const std::string& pattern) {
    check_pattern_folder(option, pattern);
    for (int f = 0; f < o.frames; ++f) {
      outputs.push_back(
          {o.frames == 1 ? option : option + std::string(" (frame ") + std::to_string(f) + ")",
           frame_path(pattern, f, o.frames)});
    }
  };
  if (images) add_frames("--output", o.output);
  if (images && !o.png.empty()) add_frames("--png", o.png);
  if (!o.report_path.empty()) outputs.push_back({"--report", o.report_path});
  return outputs;
}

// The inputs that exist, by file identity, each with what names it.
std::map<FileId, std::string> input_ids(const Options& o) {
  std::map<FileId, std::string> inputs;
  for (const NamedPath& in : input_files(o)) {
    struct stat st {};
    if (::stat(in.path.c_str(), &st) == 0) {
      inputs.emplace(FileId{st.st_dev, st.st_ino}, in.option + " " + in.path);
    }
  }
  return inputs;
}

// Each output against the file system, the inputs and the other outputs; returns the outputs by
// normalised path.
std::map<std::string, std::string> check_outputs_apart(
    const Options& o, const std::vector<Output>& outputs,
    const std::map<FileId, std::string>& inputs) {
  std::map<std::string, std::string> by_path;  // normalised path -> which output
  std::map<FileId, std::string> by_id;
  // Per folder (the frames of a pattern share one): its NAME_MAX and normalised path.
  std::map<std::string, std::pair<std::size_t, std::string>> folders;
  for (const Output& out : outputs) {
    const fs::path p(out.path);
    const std::string folder = p.parent_path().string();
    auto known = folders.find(folder);
    if (known == folders.end()) {
      const std::string probe = (p.parent_path() / "x").string();
      known = folders
                  .emplace(folder, std::pair(name_max_for(out.path),
                                             fs::path(normalised(probe)).parent_path().string()))
                  .first;
    }
    check_name(out, known->second.first);
    const std::string key = (fs::path(known->second.second) / p.filename()).string();
    if (const auto [it, fresh] = by_path.emplace(key, out.option + " " + out.path); !fresh) {
      throw UserError(out.option + " " + out.path + " is the same file as " + it->second +
                      ": give each output its own name");
    }
    if (const auto st = lstat_of(out.path)) {
      if (!S_ISREG(st->st_mode)) refuse_non_regular(out, *st);
      const FileId id{st->st_dev, st->st_ino};
      if (const auto in = inputs.find(id); in != inputs.end()) {
        throw UserError(out.option + " " + out.path + " is the same file as " + in->second +
                        ": an output may not replace an input; give another name");
      }
      if (const auto [it, fresh] = by_id.emplace(id, out.option + " " + out.path); !fresh) {
        throw UserError(out.option + " " + out.path + " is the same file as " + it->second +
                        ": give each output its own name");
      }
      if (!o.overwrite)
        refuse_existing(out, "another " + out.option.substr(0, out.option.find(' ')));
    }
  }
  return by_path;
}

// Every rank writes frame.NNNN.rank.RRRR.exr in --dump-local: refuse other outputs and inputs
// under those names, and those names taken by anything but regular files.
void check_dump_names(const Options& o, int ranks,
                      const std::map<std::string, std::string>& by_path,
                      const std::map<FileId, std::string>& inputs) {
  const std::string dump = normalised((fs::path(o.dump_local_dir) / "x").string());
  const std::string dump_dir = fs::path(dump).parent_path().string();
  const auto in_dump = [&](const std::string& normalised_path) {
    const fs::path p(normalised_path);
    return p.parent_path().string() == dump_dir &&
           is_dump_name(p.filename().string(), o.frames, ranks);
  };
  for (const auto& [path, which] : by_path) {
    if (in_dump(path)) {
      throw UserError(which + " is the same file as a local image of --dump-local " +
                      o.dump_local_dir + ": give it another name or folder");
    }
  }
  for (const NamedPath& in : input_files(o)) {
    if (in_dump(normalised(in.path))) {
      throw UserError("--dump-local " + o.dump_local_dir + " would replace " + in.option + " " +
                      in.path + ": give another folder");
    }
  }
  std::error_code ec;
  for (fs::directory_iterator it(o.dump_local_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!is_dump_name(name, o.frames, ranks)) continue;
    const Output out{"--dump-local", it->path().string()};
    const auto st = lstat_of(out.path);
    if (!st) continue;
    if (!S_ISREG(st->st_mode)) refuse_non_regular(out, *st);
    if (const auto in = inputs.find(FileId{st->st_dev, st->st_ino}); in != inputs.end()) {
      throw UserError("--dump-local " + out.path + " is the same file as " + in->second +
                      ": an output may not replace an input; give another folder");
    }
    if (!o.overwrite) refuse_existing(out, "another --dump-local folder");
  }
}

}  // namespace

void check_output_paths(const Options& o, int ranks) {
  const std::map<FileId, std::string> inputs = input_ids(o);
  const std::map<std::string, std::string> by_path = check_outputs_apart(o, outputs_of(o), inputs);
  if (!o.dump_local_dir.empty()) check_dump_names(o, ranks, by_path, inputs);
}

std::string outputs_written(const Options& o) {
  std::vector<std::string> written;
  const auto add_frames = [&](const std::string& pattern) {
    if (o.frames == 1) {
      written.push_back(frame_path(pattern, 0, 1));
    } else {
      written.push_back(frame_path(pattern, 0, o.frames) + " to " +
                        frame_path(pattern, o.frames - 1, o.frames) + " (" +
                        std::to_string(o.frames) + " frames)");
    }
  };
  if (!o.no_output && !o.redistribution_only) {
    add_frames(o.output);
    if (!o.png.empty()) add_frames(o.png);
  }
  if (!o.report_path.empty()) written.push_back(o.report_path);
  if (!o.dump_local_dir.empty()) {
    written.push_back("the local images in " + o.dump_local_dir);
  }
  if (written.empty()) return "";
  std::string line = "wrote " + written.front();
  for (std::size_t i = 1; i < written.size(); ++i) line += ", " + written[i];
  return line;
}

}  // namespace deltacast
