// Internal to deltacast::app: the steps of parse_options() (options.h), shared by its files.
// options_cli.cpp declares the options and parses argv; options_volume.cpp takes the raw layout
// and reads the files the options name (open_inputs);
// options_check.cpp checks and converts what was given; options_output.cpp checks the outputs.
#pragma once

#include <CLI/CLI.hpp>

#include <sstream>
#include <string>

#include <glm/glm.hpp>

#include "deltacast/check.h"
#include "deltacast/options.h"

namespace deltacast::detail {

// The options taken as text (the enums are bound to their fields, options_cli.cpp) (or as a unit
// other than the one Options keeps), as given on the command line, before they are checked and
// converted into Options.
struct OptionTexts {
  std::string eye, look_at, up = "0,1,0", blocks, image = "256x256", topology = "mesh";
  std::string surface_colour = "0.95,0.80,0.55";
  float ortho = 0.0f;
  std::string art = "0.98";
  std::string raw_dims, raw_type, raw_endian, raw_spacing, raw_skip, tf_range;
  std::string region = "auto", seed, composite = "direct", cache = "0";
  // The modelled machine in MB/s and microseconds (Options keeps bytes/s and seconds).
  double link_mbps = 0, hop_us = 0, overhead_us = 0, node_mbps = 0, receive_us = 0;
  std::string node = "host";
};

// Declares every option on app, bound to o and t, with the --help sections and examples.
void add_options(CLI::App& app, Options& o, OptionTexts& t);
// The raw file's layout (--dims, --type, --endian, --spacing, --header-skip): o.raw.
void parse_raw_options(const OptionTexts& t, Options& o);
// Checks and converts everything else, in the order the messages are given.
void check_options(const CLI::App& app, const OptionTexts& t, Options& o);
// --dump-local: that the folder can be created (open_inputs).
void check_dump_folder(const std::string& dir);
// --output, --png and --report.
void check_outputs(Options& o);

inline void require(bool ok, const std::string& option, const std::string& value,
                    const std::string& accepted) {
  if (!ok) throw UserError(option + " " + value + " is out of range: " + accepted);
}

template <class T>
std::string str(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

inline std::string str(const glm::vec3& v) {
  std::ostringstream s;
  s << v.x << "," << v.y << "," << v.z;
  return s.str();
}

// Runs a parser from another library whose UserError may not name the option the user typed, and
// makes its message start with that option.
template <class F>
auto naming_option(const std::string& option, F&& parse) {
  try {
    return parse();
  } catch (const UserError& e) {
    const std::string what = e.what();
    if (what.rfind(option, 0) == 0) throw;
    throw UserError(option + ": " + what);
  }
}

}  // namespace deltacast::detail
