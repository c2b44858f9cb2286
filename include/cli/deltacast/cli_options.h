// What the programs' command lines share (deltacast, deltacast-sim, deltacast-model): options
// bound to their typed fields through CLI11, each value checked as the command line is read and
// refused with one line naming the option, the value and what is accepted; and the parse, which
// turns CLI11's own refusals into one line too. Internal to the programs: not installed.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

#include "deltacast/check.h"
#include "deltacast/enum_names.h"
#include "deltacast/quote.h"
#include "deltacast/text_fields.h"

namespace deltacast::cli {

// A value as --help and the messages show it.
template <class T>
std::string str(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// "OPTION VALUE is out of range: ACCEPTED" unless ok.
inline void require(bool ok, const std::string& option, const std::string& value,
                    const std::string& accepted) {
  if (!ok) throw UserError(option + " " + value + " is out of range: " + accepted);
}

// Binds `name` to a T read by text_fields.h's parser (the whole text, blanks and one '+' aside),
// checked by ok() as the command line is read and refused with require()'s line, then given to
// store(). Text that is not a T is refused with the same line's accepted values: "--threads abc
// is not a whole number: give 1 to 256".
template <class T, class Ok, class Store>
CLI::Option* add_checked_store(CLI::App& app, const std::string& name, Ok ok,
                               const std::string& accepted, Store store, const std::string& help) {
  static_assert(std::is_arithmetic_v<T>);
  CLI::Option* option = app.add_option_function<std::string>(
      name,
      [ok, store, name, accepted](const std::string& text) {
        const std::optional<T> value = detail::parse_whole<T>(text);
        if (!value) {
          throw UserError(
              name + " " + escape_input(text) +
              (std::is_integral_v<T> ? " is not a whole number: " : " is not a number: ") +
              accepted);
        }
        require(ok(*value), name, escape_input(detail::trimmed(text)), accepted);
        store(*value);
      },
      help);
  return option->type_name(CLI::detail::type_name<T>());
}

// The same, stored in `field`, whose value --help shows as the default.
template <class T, class Ok>
CLI::Option* add_checked_option(CLI::App& app, const std::string& name, T& field, Ok ok,
                                const std::string& accepted, const std::string& help) {
  return add_checked_store<T>(
             app, name, ok, accepted, [&field](const T& value) { field = value; }, help)
      ->default_str(str(field));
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

// Whether `flag` (the help or version flag of `app` or of a subcommand given) is on the command
// line.
inline bool flag_given(const CLI::App& app, const CLI::Option* (CLI::App::*flag)() const) {
  const CLI::Option* option = (app.*flag)();
  if (option != nullptr && option->count() > 0) return true;
  for (const CLI::App* sub : app.get_subcommands()) {
    if (flag_given(*sub, flag)) return true;
  }
  return false;
}

// Runs app.parse(argc, argv). Returns what to print before exiting 0 for --help or --version,
// which win over a value an option's callback refused (the callbacks run before CLI11 looks at
// them), and nothing for a run. Throws UserError "WHAT (see PROGRAM --help)" for CLI11's own
// refusals; `unknown`, when given, words the refusal of words that are not options ("" keeps
// CLI11's).
inline std::optional<std::string> parse_command_line(
    CLI::App& app, int argc, const char* const* argv, const std::string& program,
    const std::function<std::string(const CLI::App&)>& unknown = {}) {
  const std::string see = " (see " + program + " --help)";
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    return app.help();
  } catch (const CLI::CallForVersion& e) {
    return std::string(e.what());
  } catch (const CLI::ExtrasError& e) {
    const std::string hint = unknown ? unknown(app) : std::string();
    throw UserError((hint.empty() ? std::string(e.what()) : hint) + see);
  } catch (const CLI::ParseError& e) {
    throw UserError(std::string(e.what()) + see);
  } catch (const UserError&) {
    if (flag_given(app, &CLI::App::get_help_ptr)) return app.help();
    if (flag_given(app, &CLI::App::get_version_ptr)) return app.version();
    throw;
  }
  return std::nullopt;
}

}  // namespace deltacast::cli
