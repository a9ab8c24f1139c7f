// TwisterForge engine: the one error type of the engine.
//
// Every failure the engine can report (bad scene value, degenerate curve, filament blow-up)
// is a tf::Error whose message names the parameter and, where it applies, its allowed range.
// The VTK layer catches it and turns it into vtkErrorMacro; the command line prints it.
#pragma once

#include <stdexcept>
#include <string>

namespace tf {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string &message) : std::runtime_error(message) {}
};

} // namespace tf
