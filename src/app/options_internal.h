// Internal to deltacast::app: the steps of parse_options() (options.h), shared by its files.
// options_cli.cpp parses argv and makes --help; options_bind.cpp declares the options, bound to
// their typed fields; options_check.cpp checks them against each other; options_output.cpp checks
// the outputs; options_volume.cpp reads the files the options name (open_inputs).
#pragma once

#include <CLI/CLI.hpp>

#include <sstream>
#include <string>

#include <glm/glm.hpp>

#include "deltacast/check.h"
#include "deltacast/cli_options.h"
#include "deltacast/options.h"

namespace deltacast::detail {

// Declares every option on app, each bound to its typed field of o (options_bind.cpp).
void add_options(CLI::App& app, Options& o);
// The rendering options among them (options_bind_render.cpp).
void add_render_options(CLI::App& app, Options& o);
// "X,Y,Z" of three finite numbers, or a UserError naming `option`.
glm::vec3 parse_vec3(const std::string& text, const std::string& option);
// The checks of options against each other after the parse, in the order the messages are given.
void check_options(const CLI::App& app, Options& o);
// --dump-local: that the folder can be created (open_inputs).
void check_dump_folder(const std::string& dir);
// --output, --png and --report.
void check_outputs(Options& o);

using cli::add_checked_option;
using cli::add_checked_store;
using cli::add_enum_option;
using cli::require;
using cli::str;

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
