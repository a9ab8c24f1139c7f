// TwisterForge engine: debris, pieces with inertia carried by the tornado (theory.md §9.1).
//
// One-way coupling: the funnel flow u(x) (FunnelFlow.h) moves the pieces, the pieces do not
// change the flow. A piece has a mass m, a size s (the diameter of its frontal area
// A = π s²/4) and a drag coefficient C_d. With the relative wind w = u(x) − v:
//
//     dx/dt = v,    dv/dt = k |w| w + g,    k = ρ C_d A / (2 m)  (1/m),   g = (0, 0, −g)
//
// (the quadratic drag law F = ½ ρ C_d A |w| w). Closed forms this obeys (tests): in still air
// a piece falls to the terminal speed v_t = √(g/k) as v(t) = −v_t tanh(g t / v_t),
// z(t) = z₀ − (v_t²/g) ln cosh(g t / v_t); without gravity in a uniform wind U it catches up as
// U − v(t) = U / (1 + k U t); with C_d = 0 it falls exactly as z₀ − g t²/2.
//
// Scheme. Explicit midpoint (RK2) on (x, v) for a step h:
//     a₀ = a(x, v),  x_m = x + h/2 v,  v_m = v + h/2 a₀,  x' = x + h v_m,  v' = v + h a(x_m, v_m)
// exact for a constant acceleration (so free fall is exact to round-off), second order
// otherwise. The quadratic drag is stiff for light pieces: its relaxation rate is 2 k |w|, and
// the midpoint rule is stable for h · 2k|w| < 2. A step of the simulation dt is therefore cut
// into n = ⌈dt · k |w₀| / 0.25⌉ equal substeps (1 ≤ n ≤ 64, w₀ the relative wind at the
// start of the step), a pure function of the piece's state, so it stays deterministic.
//
// Ground (GroundSurface.h). After each substep, if the chord x → x' crosses the surface
// (GroundSurface::intersect, at fraction t, normal n): the velocity at the crossing
// v_i = v + t (v' − v) is split into v_n = (v_i·n) n and v_τ; when v_i·n < 0 the collision
// gives a normal impulse (per unit mass) J = −(1 + e) v_i·n, with e = restitution for impacts
// faster than the rest speed 2 g dt and e = 0 below it (resting contact), and Coulomb friction
// takes |Δv_τ| = min(|v_τ|, μ J) off the tangential velocity. The piece continues from the
// crossing with that velocity for the rest of the substep, (1 − t) h, under the substep's mean
// acceleration. If the end point is then (or otherwise) below the surface, it is put back on
// it (z := surface height, vertically) and the remaining inward normal velocity is removed with
// the same friction rule (J = −v'·n): this is the sliding contact, in which a piece on a slope
// of angle θ accelerates at g (sin θ − μ cos θ) down it. A piece never ends a step below the
// surface.
//
// Resting and lift-off. A piece is either resting (on the ground, v = 0, not integrated) or
// flying. Emitted pieces rest. A resting piece lifts off (becomes flying) when the local wind
// speed |u(x)| exceeds the lift-off speed; a flying piece in contact with the ground comes to
// rest when its speed falls below the rest speed, the wind is at or below the lift-off speed,
// and the slope holds it (μ n_z ≥ √(1 − n_z²), i.e. tan θ ≤ μ).
//
// Randomness (the emission disk) comes from the counter-based generator (CounterRandom.h),
// keyed by (seed, 0, piece index, stream); each piece's step depends on nothing but its own
// state, so the result is bit for bit the same run to run and for any thread count.
#pragma once

#include "Bodies/WindField.h"
#include "Terrain/GroundSurface.h"
#include "Bodies/BodiesSettings.h"
#include "Vec.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tf {

/// A copy of the debris state (a checkpoint).
struct DebrisState {
  std::vector<Vec3> position, velocity;
  std::vector<double> mass, size, age;
  std::vector<std::int64_t> id;
  std::vector<std::uint8_t> flying;
};

/// What the last step did.
struct DebrisStepStats {
  std::size_t flying = 0;     ///< pieces in flight after the step
  std::size_t liftoffs = 0;   ///< resting pieces that lifted off in the step
  std::size_t landings = 0;   ///< flying pieces that came to rest in the step
  std::size_t collisions = 0; ///< substeps with a ground contact
  std::size_t substeps = 0;   ///< midpoint substeps taken by all flying pieces
};

/// Per-piece output arrays, each of length count() (3·count() for vectors); null: not written.
struct DebrisOutput {
  double *points = nullptr;   ///< positions, xyz interleaved
  double *velocity = nullptr; ///< "Velocity" (m/s), xyz interleaved
  double *speed = nullptr;    ///< "Speed" (m/s)
  double *mass = nullptr;     ///< "Mass" (kg)
  double *size = nullptr;     ///< "Size" (m)
  std::int64_t *id = nullptr; ///< "DebrisId"
  double *age = nullptr;      ///< "Age" (s, since the piece was emitted)
};

class DebrisSystem {
public:
  /// Validates the physical settings (tf::Error naming "debris.<key>"). Starts empty.
  explicit DebrisSystem(const DebrisSettings &settings);

  const DebrisSettings &settings() const { return settings_; }

  /// Removes every piece.
  void clear();

  /// Emits settings().count pieces at rest on `ground`, uniform in the disk of radius
  /// emit_radius around `center` (horizontal: ρ = R √u₀, θ = 2π u₁ in the xy-plane, then put
  /// on the surface below/above). Ids continue from the pieces already there. A point of the
  /// disk outside the surface's extent is an error.
  void emitOnGround(const GroundSurface &ground, const Vec3 &center);

  /// Adds one piece (an input point set, tests). mass, size > 0; returns its id.
  std::int64_t add(const Vec3 &position, const Vec3 &velocity, double mass, double size,
                   bool flying);

  /// One step of length dt > 0 through `wind` over `ground` (the rules at the top).
  void step(const WindField &wind, const GroundSurface &ground, double dt);

  std::size_t count() const { return position_.size(); }
  const std::vector<Vec3> &positions() const { return position_; }
  const std::vector<Vec3> &velocities() const { return velocity_; }
  const std::vector<double> &masses() const { return mass_; }
  const std::vector<double> &sizes() const { return size_; }
  const std::vector<double> &ages() const { return age_; }
  const std::vector<std::int64_t> &ids() const { return id_; }
  bool flying(std::size_t i) const { return flying_[i] != 0; }
  const DebrisStepStats &stats() const { return stats_; }

  /// k = ρ C_d A / (2 m) of piece i (1/m).
  double dragFactor(std::size_t i) const;

  DebrisState saveState() const;
  void restoreState(const DebrisState &state);

  void output(const DebrisOutput &out) const;

  /// The largest number of midpoint substeps one step is cut into.
  static constexpr int kMaxSubsteps = 64;
  /// dt · k |w₀| per substep at most (h · 2k|w| <= 0.5, a quarter of the stability limit).
  static constexpr double kMaxDragNumber = 0.25;

private:
  DebrisSettings settings_;
  std::vector<Vec3> position_, velocity_;
  std::vector<double> mass_, size_, age_;
  std::vector<std::int64_t> id_;
  std::vector<std::uint8_t> flying_;
  std::int64_t nextId_ = 0;
  DebrisStepStats stats_;
};

} // namespace tf
