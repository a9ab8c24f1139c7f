// TwisterForge engine: the one error type of the engine.
//
// Every failure the engine can report (bad scene value, degenerate curve, filament blow-up)
// is a tf::Error. An error about a scene value carries that value's key ("core.circulation",
// "funnel.keyframes[1].profile[0].z") and the offending value as text ("0") as fields, so
// that the ParaView layer names the property from the key (Scene/SceneKeys.h) instead of
// searching the message. The message has one format (Documentation/reliability.md):
//     "core.circulation" = 0 is out of range [-1e8, 1e8], not 0
//     "funnel.swirl" = "fast" must be one of "biot_savart", "local"
// The VTK layer catches it and turns it into vtkErrorMacro; the command line prints it.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace tf {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string &message) : std::runtime_error(message) {}
  /// An error about the scene value at `key` (its full path, indices included), whose text
  /// is `value` (empty when the problem is the value's absence or its type).
  Error(const std::string &message, std::string key, std::string value)
      : std::runtime_error(message), key_(std::move(key)), value_(std::move(value)) {}

  /// The scene key the error is about ("" when it is about no single key).
  const std::string &key() const { return key_; }
  /// The offending value as the message writes it ("" when there is none).
  const std::string &value() const { return value_; }

  /// The same error with `prefix` before its message (the key and value kept).
  Error withPrefix(const std::string &prefix) const {
    return Error(prefix + what(), key_, value_);
  }

private:
  std::string key_;
  std::string value_;
};

} // namespace tf
