// libFuzzer target of the engine's input paths (Documentation/reliability.md, "Fuzzing"):
// the scene parser (tf::parseScene, then the round trip through tf::sceneToJson), and the
// curve and profile inputs (tf::resampleCurve, tf::ProfileSpline, tf::ProfileKeyframes),
// both from parsed scenes and from raw binary doubles (NaN, inf, denormals, huge values:
// what a JSON document cannot carry but a ParaView property or a code-built scene can).
//
// The contract checked: every input either is accepted or throws tf::Error. Anything else —
// another exception, a crash, a sanitizer report (ASan, UBSan), a hang (-timeout) or a
// non-finite value from an accepted input — is a failure (abort(), which libFuzzer reports).
//
// Input format: a first byte 0xFF selects the binary mode (Testing/Fuzz/corpus/bin_*):
//   byte 1: bit 0 polyline (else spline), bit 1 closed, bits 2-7 + 1: segments (1..64)
//   byte 2: the number of core points P (mod 32); then P x 3 doubles (little endian), then
//   the rest as (z, r) pairs of a profile.
// Any other input is a scene document (Testing/Fuzz/corpus/*.json).
#include "Core/CurveResampling.h"
#include "Error.h"
#include "Funnel/ProfileKeyframes.h"
#include "Funnel/ProfileSpline.h"
#include "Scene/Scene.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

[[noreturn]] void failure(const char *what, const std::string &detail = "") {
  std::fprintf(stderr, "FuzzScene: %s %s\n", what, detail.c_str());
  std::abort();
}

bool finite(const tf::Vec3 &v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// resampleCurve either throws tf::Error or returns the right number of finite points.
void checkCurve(const std::vector<tf::Vec3> &points, tf::CurveInterpolation interpolation,
                bool closed, int segments) {
  std::vector<tf::Vec3> out;
  try {
    out = tf::resampleCurve(points, interpolation, closed, segments);
  } catch (const tf::Error &) {
    return;
  }
  const std::size_t expected = closed ? std::size_t(segments) : std::size_t(segments) + 1;
  if (out.size() != expected)
    failure("resampleCurve: wrong point count", std::to_string(out.size()));
  for (const tf::Vec3 &q : out)
    if (!finite(q))
      failure("resampleCurve: a non-finite point from accepted input");
  (void)tf::polylineLength(out, closed);
}

/// A spline either throws tf::Error or evaluates. `validated`: the points passed validateScene,
/// so the spline must also be finite and positive at its points and in between (a raw
/// ProfileSpline accepts any finite points, e.g. z = ±1e308, whose spline overflows: the
/// scene's validation is what rejects those).
void checkProfile(const std::vector<tf::Vec2> &zr, bool validated) {
  try {
    const tf::ProfileSpline spline(zr);
    const double lo = spline.zMin(), hi = spline.zMax();
    for (int k = 0; k <= 32; ++k) {
      const double z = lo + (hi - lo) * k / 32.0;
      (void)spline.radius(z);
      (void)spline.slope(z);
      (void)spline.curvature2(z);
    }
    (void)spline.minRadius(8);
    if (!validated)
      return;
    for (std::size_t j = 0; j < zr.size(); ++j) {
      const double r = spline.radius(zr[j].x);
      // The middle as z_j + (z_j+1 − z_j)/2: the validation keeps the difference finite, while
      // z_j + z_j+1 can overflow (two z near −1e308: found by the fuzzer in this check itself).
      const double mid =
          j + 1 < zr.size() ? spline.radius(zr[j].x + 0.5 * (zr[j + 1].x - zr[j].x)) : r;
      if (!std::isfinite(r) || !std::isfinite(mid) || !(mid > 0.0))
        failure("ProfileSpline: a validated profile gives r <= 0 or a non-finite r");
    }
  } catch (const tf::Error &) {
  }
}

void fuzzScene(const std::string &text) {
  tf::Scene scene;
  try {
    scene = tf::parseScene(text, "/nonexistent");
  } catch (const tf::Error &) {
    return; // rejected with a message: fine
  }
  // Accepted: the validator agrees, the round trip is exact, the curves and profiles work.
  try {
    tf::validateScene(scene);
  } catch (const tf::Error &e) {
    failure("validateScene rejects what parseScene accepted:", e.what());
  }
  std::string json;
  try {
    json = tf::sceneToJson(scene);
  } catch (const tf::Error &) {
    return; // e.g. a name that is not valid UTF-8 cannot be written: reported, fine
  }
  try {
    const tf::Scene back = tf::parseScene(json, "/nonexistent");
    if (tf::sceneToJson(back) != json)
      failure("round trip changed the scene:", json);
  } catch (const tf::Error &e) {
    failure("sceneToJson wrote what parseScene rejects:", std::string(e.what()) + "\n" + json);
  }
  const tf::CoreSettings &c = scene.core;
  if (c.segments <= 4096 && c.points.size() <= 256)
    checkCurve(c.points, c.interpolation, c.closed, c.segments);
  std::vector<tf::ProfileKeyframes::Keyframe> keys;
  for (const tf::ProfileKeyframe &k : scene.funnel.keyframes) {
    checkProfile(k.profile, true);
    keys.push_back({k.time, k.profile});
  }
  try {
    const tf::ProfileKeyframes blend(keys);
    const double t0 = keys.front().time, t1 = keys.back().time;
    for (int k = 0; k <= 8; ++k) {
      const double t = t0 + (t1 - t0) * k / 8.0;
      const double r = blend.radius(t, 0.5 * (blend.zMin() + blend.zMax()));
      (void)blend.slope(t, blend.zMin());
      if (!std::isfinite(r))
        failure("ProfileKeyframes: non-finite blended radius of a valid scene");
    }
  } catch (const tf::Error &e) {
    failure("ProfileKeyframes rejects the keyframes of a valid scene:", e.what());
  }
}

void fuzzBinary(const std::uint8_t *data, std::size_t size) {
  if (size < 3)
    return;
  const bool polyline = data[1] & 1, closed = data[1] & 2;
  const int segments = 1 + (data[1] >> 2);
  const std::size_t pointCount = data[2] % 32;
  std::vector<double> values((size - 3) / sizeof(double));
  if (!values.empty())
    std::memcpy(values.data(), data + 3, values.size() * sizeof(double));
  std::size_t v = 0;
  std::vector<tf::Vec3> points;
  for (std::size_t i = 0; i < pointCount && v + 3 <= values.size(); ++i, v += 3)
    points.emplace_back(values[v], values[v + 1], values[v + 2]);
  checkCurve(points,
             polyline ? tf::CurveInterpolation::Polyline : tf::CurveInterpolation::Spline,
             closed, segments);
  std::vector<tf::Vec2> zr;
  for (; v + 2 <= values.size(); v += 2)
    zr.emplace_back(values[v], values[v + 1]);
  checkProfile(zr, false);
  // The same values through validateScene, as the ParaView properties deliver them.
  tf::Scene scene = tf::defaultScene();
  if (points.size() >= 2)
    scene.core.points = points;
  scene.core.segments = segments + 1;
  scene.core.closed = closed;
  if (zr.size() >= 2)
    scene.funnel.keyframes = {tf::ProfileKeyframe{0.0, zr}};
  try {
    tf::validateScene(scene);
  } catch (const tf::Error &) {
    return;
  }
  checkCurve(scene.core.points, scene.core.interpolation, closed, scene.core.segments);
  for (const tf::ProfileKeyframe &k : scene.funnel.keyframes)
    checkProfile(k.profile, true);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  try {
    if (size > 0 && data[0] == 0xFF)
      fuzzBinary(data, size);
    else
      fuzzScene(std::string(reinterpret_cast<const char *>(data), size));
  } catch (const tf::Error &e) {
    failure("tf::Error escaped a check:", e.what());
  } catch (const std::exception &e) {
    failure("an exception other than tf::Error:", e.what());
  }
  return 0;
}
