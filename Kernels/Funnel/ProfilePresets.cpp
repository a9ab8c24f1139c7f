// TwisterForge engine: preset funnel profiles (theory.md §3.1).
#include "Funnel/ProfilePresets.h"

#include "Error.h"
#include "Format.h"

#include <cmath>
#include <sstream>
#include <utility>

namespace tf {

namespace {

struct PresetEntry {
  ProfilePreset preset;
  const char *name;
};

// The one table of names; the enum <-> name conversions and the error message all read it.
const PresetEntry kPresets[] = {
    {ProfilePreset::Cone, "cone"},         {ProfilePreset::V, "v"},
    {ProfilePreset::Wedge, "wedge"},       {ProfilePreset::Cylinder, "cylinder"},
    {ProfilePreset::HourGlass, "hourglass"}, {ProfilePreset::CShape, "c_shape"},
    {ProfilePreset::Shtern, "shtern"},
};

void requirePositive(double value, const char *name) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    std::ostringstream os;
    os << name << ": must be finite and > 0 (got " << formatNumber(value) << ")";
    throw Error(os.str(), name, formatNumber(value));
  }
}

// r / baseRadius = g(s), s = z / height: the analytic shapes of ProfilePresets.h.
double shapeFactor(ProfilePreset preset, double s) {
  switch (preset) {
  case ProfilePreset::Cone:      return 1.0 + 2.0 * s;
  case ProfilePreset::V:         return 1.0 + 8.0 * s;
  case ProfilePreset::Wedge:     return 1.0 + 0.5 * s * s;
  case ProfilePreset::Cylinder:  return 1.0;
  case ProfilePreset::HourGlass: return 1.0 + 0.5 * s - 0.65 * std::sin(kPi * s);
  case ProfilePreset::CShape:    return 1.0 + 0.5 * s + 0.8 * std::sin(kPi * s);
  case ProfilePreset::Shtern:    break; // sampled from the stream function, not a g(s)
  }
  throw Error("preset: no analytic shape for \"" + profilePresetName(preset) + "\"");
}

// The "shtern" preset: ShternDefaults samples scaled as documented in ProfilePresets.h.
std::vector<Vec2> shternPreset(double height, double baseRadius) {
  using D = ShternDefaults;
  std::vector<Vec2> zr = presetProfileShtern(D::Wc, D::Wp, D::Wr, D::Re, D::rMin, D::rMax, D::samples);
  const double z0 = zr.front().x, zSpan = zr.back().x - z0;
  for (Vec2 &p : zr)
    p = Vec2((p.x - z0) / zSpan * height, p.y / D::rMin * baseRadius);
  zr.back().x = height; // exact top despite rounding in the division
  return zr;
}

} // namespace

const std::vector<ProfilePreset> &allProfilePresets() {
  static const std::vector<ProfilePreset> all = [] {
    std::vector<ProfilePreset> v;
    for (const PresetEntry &e : kPresets)
      v.push_back(e.preset);
    return v;
  }();
  return all;
}

std::string profilePresetName(ProfilePreset preset) {
  for (const PresetEntry &e : kPresets)
    if (e.preset == preset)
      return e.name;
  throw Error("preset: unknown enum value " + std::to_string(static_cast<int>(preset)));
}

ProfilePreset profilePresetFromName(const std::string &name) {
  std::string allowed;
  for (const PresetEntry &e : kPresets) {
    if (name == e.name)
      return e.preset;
    allowed += (allowed.empty() ? "\"" : ", \"") + std::string(e.name) + "\"";
  }
  throw Error("preset: unknown profile preset \"" + name + "\" (allowed: " + allowed + ")");
}

std::vector<Vec2> presetProfile(ProfilePreset preset, double height, double baseRadius) {
  requirePositive(height, "preset.height");
  requirePositive(baseRadius, "preset.base_radius");
  if (preset == ProfilePreset::Shtern)
    return shternPreset(height, baseRadius);
  constexpr int kSamples = 9;
  std::vector<Vec2> zr;
  zr.reserve(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    const double s = static_cast<double>(k) / (kSamples - 1);
    zr.emplace_back(s * height, baseRadius * shapeFactor(preset, s));
  }
  return zr;
}

std::vector<Vec2> presetProfileShtern(double Wc, double Wp, double Wr, double Re, double rMin,
                                      double rMax, int samples) {
  const std::pair<double, const char *> coefficients[] = {{Wc, "shtern.Wc"}, {Wp, "shtern.Wp"},
                                                          {Wr, "shtern.Wr"}};
  for (const auto &c : coefficients)
    if (!std::isfinite(c.first)) {
      std::ostringstream os;
      os << c.second << ": must be finite (got " << formatNumber(c.first) << ")";
      throw Error(os.str());
    }
  if (!std::isfinite(Re) || Re == 0.0) {
    std::ostringstream os;
    os << "shtern.Re: must be finite and nonzero (> 0 an updraft, < 0 a vortex sink; got "
       << formatNumber(Re) << ")";
    throw Error(os.str(), "shtern.Re", formatNumber(Re));
  }
  requirePositive(rMin, "shtern.rMin");
  if (!std::isfinite(rMax) || !(rMax > rMin)) {
    std::ostringstream os;
    os << "shtern.rMax: must be finite and > shtern.rMin = " << formatNumber(rMin) << " (got "
       << formatNumber(rMax) << ")";
    throw Error(os.str());
  }
  if (samples < 2)
    throw Error("shtern.samples: must be >= 2 (got " + std::to_string(samples) + ")");

  std::vector<Vec2> zr;
  zr.reserve(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    const double r = rMin + (rMax - rMin) * k / (samples - 1);
    // Zero level set of Shtern's stream function (theory.md §3.1; paper §5.1 Eq. 7).
    // At Re = −2 the r^{Re+2}/(Re+2) term is its limit ln r (the integral of r^{Re+1}).
    const double wrTerm = std::abs(Re + 2.0) < 1e-12 ? Wr * std::log(r)
                                                     : Wr * std::pow(r, Re + 2.0) / (Re + 2.0);
    const double z = (Wc * r * r / 2.0 + Wp * std::pow(r, 4.0) / 4.0 + wrTerm) / Re;
    if (!std::isfinite(z))
      throw Error("shtern: z(r) overflows at r = " + formatNumber(r) + "; lower rMax or Re");
    if (!zr.empty() && !(z > zr.back().x)) {
      std::ostringstream os;
      os << "shtern: z(r) must be strictly increasing over [rMin, rMax] = [" << formatNumber(rMin)
         << ", " << formatNumber(rMax) << "] (sample " << k << ": r = " << formatNumber(r)
         << ", z = " << formatNumber(z) << " <= previous " << formatNumber(zr.back().x)
         << "); lower rMax or change the coefficients";
      throw Error(os.str());
    }
    zr.emplace_back(z, r);
  }
  return zr;
}

} // namespace tf
