// The output options: --output, --png, --report and --dump-local, and the file names
// of each frame.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "deltacast/options.h"
#include "options_internal.h"

namespace deltacast {

namespace detail {

// --dump-local is created by the frame loop, after every other check has passed, so that a run
// refused here leaves nothing behind; this makes sure that creating it will work.
void check_dump_folder(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(dir);
  if (fs::exists(p, ec) && !fs::is_directory(p, ec)) {
    throw UserError("--dump-local " + dir + " is not a folder: give a folder name");
  }
  // The deepest part of the path that exists must be a folder this process may write into.
  fs::path existing = p;
  while (!existing.empty() && !fs::exists(existing, ec)) existing = existing.parent_path();
  if (existing.empty()) existing = ".";
  if (!fs::is_directory(existing, ec)) {
    throw UserError("--dump-local " + dir + ": cannot create the folder, " + existing.string() +
                    " is not a folder");
  }
  if (::access(existing.c_str(), W_OK) != 0) {
    throw UserError("--dump-local " + dir + ": the folder " + existing.string() +
                    " is not writable");
  }
}

void check_outputs(Options& o) {
  if (o.output.empty() && !o.no_output) {
    throw UserError("--output is empty: give an EXR file name, or --no-output");
  }
  const auto has_extension = [](const std::string& path, const char* extension) {
    return std::filesystem::path(path).extension() == extension;
  };
  if (!o.no_output && !has_extension(o.output, ".exr")) {
    throw UserError("--output " + o.output + " does not end in .exr: give an EXR file name");
  }
  if (!o.png.empty() && !has_extension(o.png, ".png")) {
    throw UserError("--png " + o.png + " does not end in .png: give a PNG file name");
  }
  if (!o.no_output) (void)frame_path(o.output, 0, o.frames);  // checks the pattern
  if (!o.png.empty()) {
    try {
      (void)frame_path(o.png, 0, o.frames);
    } catch (const UserError&) {
      throw UserError("--png " + o.png +
                      " has a bad frame pattern: use one %d or %04d for the frame number");
    }
  }
  if (!o.report_path.empty()) {
    const auto ends_with = [&](const std::string& s) {
      return o.report_path.size() >= s.size() &&
             o.report_path.compare(o.report_path.size() - s.size(), s.size(), s) == 0;
    };
    if (ends_with(".json")) {
      o.report_format = ReportFormat::Json;
    } else if (ends_with(".csv")) {
      o.report_format = ReportFormat::Csv;
    } else {
      throw UserError("--report " + o.report_path +
                      " has an unknown format: name a .json or "
                      ".csv file");
    }
  }
}

}  // namespace detail

std::string dump_local_path(const std::string& dir, int frame, int rank) {
  char name[64];
  std::snprintf(name, sizeof name, "frame.%04d.rank.%04d.exr", frame, rank);
  return (std::filesystem::path(dir) / name).string();
}

std::string frame_path(const std::string& pattern, int frame, int frames) {
  const auto percent = pattern.find('%');
  if (percent == std::string::npos) {
    if (frames == 1) return pattern;
    const auto slash = pattern.find_last_of('/');
    auto dot = pattern.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
      dot = pattern.size();
    }
    char number[16];
    std::snprintf(number, sizeof number, ".%04d", frame);
    return pattern.substr(0, dot) + number + pattern.substr(dot);
  }
  // Exactly one %d or %0Nd, nothing else with a percent sign.
  std::size_t end = percent + 1;
  int width = 0;
  if (end < pattern.size() && pattern[end] == '0') {
    ++end;
    while (end < pattern.size() && pattern[end] >= '0' && pattern[end] <= '9') {
      // Anything past 10 stays 10 (refused below), so a long run of digits cannot overflow.
      width = std::min(width * 10 + (pattern[end] - '0'), 10);
      ++end;
    }
  }
  if (end >= pattern.size() || pattern[end] != 'd' || width > 9 ||
      pattern.find('%', end) != std::string::npos) {
    throw UserError("--output " + pattern +
                    " has a bad frame pattern: use one %d or %04d for the frame number");
  }
  char number[16];
  std::snprintf(number, sizeof number, "%0*d", width, frame);
  return pattern.substr(0, percent) + number + pattern.substr(end + 1);
}

}  // namespace deltacast
