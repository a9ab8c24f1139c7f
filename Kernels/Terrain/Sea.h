// TwisterForge engine: the "sea" terrain, a ground that moves (theory.md §5.10).
//
// The sea's surface is a sum of travelling sinusoidal (Airy) waves about the mean level z = 0,
//
//     h(x, y, t) = Σ_k a_k cos(κ_k · (x, y) − ω_k t + φ_k),
//     κ_k = (2π / λ_k) (cos θ_k, sin θ_k),   ω_k = |κ_k| c_k,
//
// a_k the amplitude, λ_k the wavelength, θ_k the direction the wave travels to (from +x,
// counter-clockwise), c_k its phase speed and φ_k its phase. A speed of 0 stands for the
// deep-water dispersion relation ω² = g |κ| (c = sqrt(g λ / 2π), g = 9.81 m/s²). Its gradient
// and upward unit normal are closed forms,
//
//     ∇h = −Σ_k a_k κ_k sin(κ_k · (x, y) − ω_k t + φ_k),   n = (−h_x, −h_y, 1) / |(−h_x, −h_y, 1)|.
//
// SeaField is the flat form (no STL, no virtuals): the functions below run on the host and in
// `omp declare target` code alike. SeaSurface is the GroundSurface of the sea at one time
// (setTime): the core's anchoring, the debris and the particles' lift query it.
#pragma once

#include "Terrain/GroundSurface.h"
#include "Terrain/TerrainSettings.h"
#include "Vec.h"

#include <cmath>

namespace tf {

/// Standard gravity of the deep-water dispersion relation (m/s²).
constexpr double kSeaGravity = 9.81;

/// One wave as the evaluation needs it.
struct SeaWaveTerm {
  double amplitude = 0.0; ///< a (m)
  double kx = 0.0, ky = 0.0; ///< wave vector κ (rad/m)
  double omega = 0.0;     ///< angular frequency ω (rad/s)
  double phase = 0.0;     ///< φ (rad)
};

/// The sea: the waves whose amplitude is not 0.
struct SeaField {
  int nWaves = 0;
  SeaWaveTerm waves[kSeaWaves];
};

/// The sea of the terrain's wave keys (degrees to radians, the deep-water speed for speed 0).
SeaField seaField(const TerrainSettings &terrain);
/// The angular frequency of one wave: |κ| c, or sqrt(g |κ|) for c = 0.
double seaOmega(double wavelength, double speed);
/// The sea's relief bound Σ |a_k|: |h| never exceeds it.
double seaAmplitudeSum(const SeaField &sea);

#pragma omp declare target

/// h(x, y, t) and its gradient (dhdx, dhdy).
inline double seaHeight(const SeaField &sea, double x, double y, double t, double &dhdx,
                        double &dhdy) {
  double h = 0.0;
  dhdx = 0.0;
  dhdy = 0.0;
  for (int k = 0; k < sea.nWaves; ++k) {
    const SeaWaveTerm &w = sea.waves[k];
    const double arg = w.kx * x + w.ky * y - w.omega * t + w.phase;
    const double c = std::cos(arg), s = std::sin(arg);
    h += w.amplitude * c;
    dhdx -= w.amplitude * w.kx * s;
    dhdy -= w.amplitude * w.ky * s;
  }
  return h;
}

/// ∂h/∂t at (x, y, t): the vertical speed of the water surface above a fixed point.
inline double seaHeightRate(const SeaField &sea, double x, double y, double t) {
  double r = 0.0;
  for (int k = 0; k < sea.nWaves; ++k) {
    const SeaWaveTerm &w = sea.waves[k];
    r += w.amplitude * w.omega * std::sin(w.kx * x + w.ky * y - w.omega * t + w.phase);
  }
  return r;
}

#pragma omp end declare target

struct ParticleHint; // Funnel/FlowField.h

/// Particles below the water after a step are put back onto it at their (x, y):
/// z = max(z, h(x, y, t)) over [0, n), t the time at the step's end. Returns how many moved.
/// Each particle's answer depends on its own position only (any thread count, any piece).
/// `hints` (may be null): the particles' persistent hints, a lifted particle's certificate
/// lowered by its lift (lowerParticleHint).
std::size_t liftOntoSea(const SeaField &sea, double t, const double *x, const double *y,
                        double *z, std::size_t n, int threads, ParticleHint *hints = nullptr);

/// The sea surface at one time (setTime), over the whole xy plane.
class SeaSurface final : public GroundSurface {
public:
  explicit SeaSurface(const SeaField &sea) : sea_(sea) {}

  const SeaField &field() const { return sea_; }
  double time() const { return time_; }
  void setTime(double t) { time_ = t; }

  bool heightAt(double x, double y, double &z, Vec3 &normal) const override {
    double hx = 0.0, hy = 0.0;
    z = seaHeight(sea_, x, y, time_, hx, hy);
    const double len = std::sqrt(hx * hx + hy * hy + 1.0);
    normal = Vec3(-hx / len, -hy / len, 1.0 / len);
    return true;
  }

  /// The first crossing into the water along a→b: the segment is cut into pieces no longer
  /// (in xy) than an eighth of the shortest wavelength, the first piece whose end lies below
  /// the surface is bisected to round-off.
  bool intersect(const Vec3 &a, const Vec3 &b, GroundHit &hit) const override;

private:
  SeaField sea_;
  double time_ = 0.0;
};

} // namespace tf
