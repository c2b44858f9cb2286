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
#include "deltacast/options.h"

namespace deltacast::detail {

// Declares every option on app, each bound to its typed field of o (options_bind.cpp).
void add_options(CLI::App& app, Options& o);
// The checks of options against each other after the parse, in the order the messages are given.
void check_options(const CLI::App& app, Options& o);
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

// Binds `name` to a T that CLI11 converts (with its own message for text that is not a T), checked
// by ok() as the command line is read and refused with require()'s line, then given to store().
template <class T, class Ok, class Store>
CLI::Option* add_checked_store(CLI::App& app, const std::string& name, Ok ok,
                               const std::string& accepted, Store store, const std::string& help) {
  return app.add_option_function<T>(
      name,
      [ok, store, name, accepted](const T& value) {
        require(ok(value), name, str(value), accepted);
        store(value);
      },
      help);
}

// The same, stored in `field`.
template <class T, class Ok>
CLI::Option* add_checked_option(CLI::App& app, const std::string& name, T& field, Ok ok,
                                const std::string& accepted, const std::string& help) {
  return add_checked_store<T>(
      app, name, ok, accepted, [&field](const T& value) { field = value; }, help);
}

// Binds an option to its enum field through the enum's table (enum_names.h): the name given is
// parsed without regard to case as the command line is read, an unknown one refused with the
// table's message, and --help shows the field's default by name.
template <class E, std::size_t N>
CLI::Option* add_enum_option(CLI::App& app, const std::string& name, E& field,
                             const EnumTable<E, N>& table, const std::string& help) {
  CLI::Option* option = app.add_option_function<std::string>(
      name,
      [&field, &table, name](const std::string& text) { field = parse_enum(table, text, name); },
      help);
  option->default_str(std::string(name_of(table, field)));
  return option;
}

}  // namespace deltacast::detail
