// TwisterForge engine: the one number formatter of the engine's messages and documents.
//
// Every number an error message, a key table or a document writes goes through
// formatNumber(): the shortest text that reads back to the same double ("0.001", "1e8",
// "0.1", never std::to_string's "0.100000"). Integers (counts, indices) stay std::to_string.
// It lives at the root so that the physics code (Core/, Funnel/, Terrain/, ...) can use it
// without depending on the scene schema (Scene/ depends on the physics, never the reverse).
#pragma once

#include "Vec.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

namespace tf {

namespace detail {
/// Tidies the exponent: "1e+08" -> "1e8", "1e-05" -> "1e-5".
inline std::string tidyExponent(std::string text) {
  const std::size_t e = text.find('e');
  if (e != std::string::npos) {
    std::string mantissa = text.substr(0, e), exponent = text.substr(e + 1);
    std::string sign;
    if (exponent[0] == '+' || exponent[0] == '-') {
      sign = exponent[0] == '-' ? "-" : "";
      exponent.erase(0, 1);
    }
    exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
    text = mantissa + "e" + sign + exponent;
  }
  return text;
}
} // namespace detail

/// The shortest text that reads back to the same double ("0.001", "1e8", "-2.5"); "nan",
/// "inf" and "-inf" for the non-finite values.
inline std::string formatNumber(double v) {
  if (std::isnan(v))
    return "nan";
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  char buf[64];
  char *end = buf;
  for (int precision = 6; precision <= 17; ++precision) {
    end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision).ptr;
    double back = 0.0;
    std::from_chars(buf, end, back);
    if (back == v)
      break;
  }
  return detail::tidyExponent(std::string(buf, end));
}

/// A computed quantity (a time, a step) to `digits` significant digits ("0.0576", "0.00109",
/// "1.2e-5", exponents as formatNumber writes them); a value a user typed: formatNumber.
inline std::string formatRounded(double v, int digits) {
  if (!std::isfinite(v))
    return formatNumber(v);
  char buf[64];
  char *end =
    std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, std::max(1, digits)).ptr;
  return detail::tidyExponent(std::string(buf, end));
}

/// A vector as the messages write it: "(x, y, z)", each component by formatNumber().
inline std::string formatVector(const Vec3 &v) {
  return "(" + formatNumber(v.x) + ", " + formatNumber(v.y) + ", " + formatNumber(v.z) + ")";
}

} // namespace tf
