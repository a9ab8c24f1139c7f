// The flag parsing that `twisterforge run` (twisterforge.cxx) and `twisterforge bench`
// (Bench.cxx, also the VTK-free twisterforge-bench) share: a usage error type (each
// subcommand prints it with its own usage text and exits 2), a flag's value, and integer and
// real values checked against their range. Plain C++, no VTK.
#ifndef TwisterForge_CommandLineFlags_h
#define TwisterForge_CommandLineFlags_h

#include <cmath>
#include <cstddef>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace tfcli {

/// A usage error: the subcommand prints the message with its usage text and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The value after the flag args[i] (i is moved onto it), or a UsageError "FLAG needs a value".
inline const std::string &flagValue(const std::vector<std::string> &args, std::size_t &i) {
  if (i + 1 >= args.size())
    throw UsageError(args[i] + " needs a value");
  return args[++i];
}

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
  if (used != value.size() || v < lo || v > hi)
    throw UsageError(flag + " must be an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got \"" + value + "\"");
  return v;
}

/// `value` as a finite number >= lo, the whole string; else a UsageError naming the flag, the
/// bound and the value.
inline double parseReal(const std::string &flag, const std::string &value, double lo) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (used != value.size() || !std::isfinite(v) || v < lo)
    throw UsageError(flag + " must be a number >= " + std::to_string(lo) + ", got \"" + value +
                     "\"");
  return v;
}

} // namespace tfcli

#endif
