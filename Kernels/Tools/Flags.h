// The command-line flags of the engine's tools on CLI11: `twisterforge run` and `twisterforge
// bench` (Filters/CommandLine/twisterforge.cxx) and the VTK-free twisterforge-bench
// (Testing/Benchmark/BenchMain.cpp) share them. Every valued flag takes its value as
// `--flag VALUE` or `--flag=VALUE`; a bad value is a usage error naming the flag, its allowed
// range and the value; every usage error is printed with the usage of the (sub)command it
// belongs to and exits 2 (parseCommandLine). Plain C++, no VTK.
#ifndef TwisterForge_Tools_Flags_h
#define TwisterForge_Tools_Flags_h

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstddef>
#include <exception>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace tf {
namespace tools {

/// A usage error found by a flag's own check: printed with the usage text, exit code 2.
struct UsageError : CLI::ValidationError {
  explicit UsageError(const std::string &message) : CLI::ValidationError(message) {}
};

/// `value` as an integer in [lo, hi], the whole string; else a UsageError naming the flag,
/// the range and the value.
inline long parseInteger(const std::string &flag, const std::string &value, long lo, long hi) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(value, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (value.empty() || used != value.size() || v < lo || v > hi)
    throw UsageError(flag + " must be an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got \"" + value + "\"");
  return v;
}

/// `value` as a finite number >= lo (> lo when `strict`), the whole string; else a UsageError
/// naming the flag, the bound and the value.
inline double parseReal(const std::string &flag, const std::string &value, double lo,
                        bool strict = false) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (value.empty() || used != value.size() || !std::isfinite(v) || v < lo || (strict && v == lo)) {
    std::ostringstream bound;
    bound << lo;
    throw UsageError(flag + " must be a finite number " + (strict ? "> " : ">= ") + bound.str() +
                     ", got \"" + value + "\"");
  }
  return v;
}

/// `value` if it is one of `choices`; else a UsageError naming the flag and the choices.
inline std::string parseChoice(const std::string &flag, const std::string &value,
                               const std::vector<std::string> &choices) {
  for (const std::string &c : choices)
    if (value == c)
      return value;
  std::string list;
  for (std::size_t i = 0; i < choices.size(); ++i)
    list += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  throw UsageError(flag + " must be " + list + ", got \"" + value + "\"");
}

/// `--flag N`: an integer in [lo, hi] into `target`.
template <typename Int>
CLI::Option *addInteger(CLI::App &app, const std::string &flag, Int &target, long lo, long hi,
                        const std::string &help) {
  return app
      .add_option_function<std::string>(
          flag, [&target, flag, lo, hi](const std::string &v) { target = Int(parseInteger(flag, v, lo, hi)); },
          help)
      ->type_name("N");
}

/// `--flag X`: a finite number >= lo (> lo when `strict`) into `target`.
inline CLI::Option *addReal(CLI::App &app, const std::string &flag, double &target, double lo,
                            bool strict, const std::string &help) {
  return app
      .add_option_function<std::string>(
          flag, [&target, flag, lo, strict](const std::string &v) { target = parseReal(flag, v, lo, strict); },
          help)
      ->type_name("X");
}

/// `--flag WORD`: one of `choices` into `target`.
inline CLI::Option *addChoice(CLI::App &app, const std::string &flag, std::string &target,
                              const std::vector<std::string> &choices, const std::string &help) {
  std::string names;
  for (const std::string &c : choices)
    names += (names.empty() ? "" : "|") + c;
  return app
      .add_option_function<std::string>(
          flag, [&target, flag, choices](const std::string &v) { target = parseChoice(flag, v, choices); },
          help)
      ->type_name(names);
}

/// `text` broken into lines of at most `width` characters at spaces (its own line breaks kept).
inline std::string wrapText(const std::string &text, std::size_t width) {
  std::string out, line, word;
  auto flushWord = [&]() {
    if (word.empty())
      return;
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    word.clear();
  };
  for (const char c : text) {
    if (c == ' ') {
      flushWord();
    } else if (c == '\n') {
      flushWord();
      out += line + "\n";
      line.clear();
    } else {
      word += c;
    }
  }
  flushWord();
  return out + line;
}

/// The help: "usage: " and the given synopsis (the flags at a glance) instead of CLI11's
/// generated usage, then `about` (what the command does), then the options as CLI11 lays them
/// out, their descriptions wrapped to the terminal's usual 100 columns.
class UsageFormatter : public CLI::Formatter {
public:
  static constexpr std::size_t kWidth = 100;
  static constexpr std::size_t kColumn = 26;

  UsageFormatter(std::string synopsis, std::string about)
      : synopsis_(std::move(synopsis)), about_(std::move(about)) {
    column_width(kColumn);
  }
  std::string make_usage(const CLI::App *, std::string) const override {
    std::string usage = "usage: " + synopsis_;
    if (usage.back() != '\n')
      usage += "\n";
    return about_.empty() ? usage : usage + "\n" + wrapText(about_, kWidth) + "\n";
  }
  std::string make_description(const CLI::App *) const override { return ""; }
  std::string make_option_desc(const CLI::Option *option) const override {
    return wrapText(option->get_description(), kWidth - kColumn);
  }

private:
  std::string synopsis_;
  std::string about_;
};

/// Gives `app` its help: the usage line (`synopsis`, after "usage: ") and what it does.
inline void setUsage(CLI::App &app, const std::string &synopsis, const std::string &about = "") {
  app.formatter(std::make_shared<UsageFormatter>(synopsis, about));
}

/// Parses the command line into `app`'s options. Returns -1 when the program is to go on;
/// otherwise the exit status to return at once: 0 after --help (the usage of the command or
/// subcommand it follows, on stdout) or --version, 2 after a usage error ("PROGRAM: message",
/// an empty line and the usage of the (sub)command the error is in, on stderr).
inline int parseCommandLine(CLI::App &app, int argc, const char *const *argv) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::CallForHelp &) {
    const CLI::App *target = &app;
    for (const CLI::App *sub : app.get_subcommands())
      target = sub;
    std::cout << target->help();
    return 0;
  } catch (const CLI::CallForVersion &e) {
    std::cout << e.what() << "\n";
    return 0;
  } catch (const CLI::ParseError &e) {
    const CLI::App *target = &app;
    std::string name = app.get_name();
    for (const CLI::App *sub : app.get_subcommands()) {
      target = sub;
      name += " " + sub->get_name();
    }
    std::cerr << name << ": " << e.what() << "\n\n" << target->help();
    return 2;
  }
}

} // namespace tools
} // namespace tf

#endif
