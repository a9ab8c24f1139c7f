// TwisterForge engine: the vortex-filament core and its self-induced motion (theory.md §2).
//
// The core is a polyline q_0..q_N (q_0 the base, q_N the top), open or closed (a ring, for
// validation). Each vertex moves with
//
//   v = v_LIA + v_BS + v_image + v_wind   (v_wind = W(t), AmbientWind.h: a vector or keyframes)
//
// v_BS sums the Biot–Savart velocity of every segment not incident on the vertex
// (BiotSavart.h); v_LIA replaces the two incident ones (LocalInduction.h); v_image is the
// Biot–Savart velocity of the mirrored, reversed polyline under the ground (GroundPlane.h).
// An end lying on the ground is anchored: its LIA takes the image segment as its missing
// neighbour, its normal velocity is removed and it is put back on the ground after each step.
// A top end off the ground is tethered (wind only) or free: Biot–Savart of the other
// segments plus the one-sided LIA of its incident segment (LocalInduction.h), as an aloft base.
// Time integration is classical RK4 of v plus the core's smoothing (CoreSmoothing.h: a
// fourth-derivative hyperviscosity of rate σ, 0 = off); after each step the polyline is kept
// healthy by splitting long segments at Catmull–Rom midpoints and merging short ones.
#pragma once

#include "Core/GroundPlane.h"
#include "Error.h"
#include "Core/CoreSettings.h"
#include "Vec.h"

#include <vector>

namespace tf {

/// The state of a filament: its vertices and how its ends are held.
struct Filament {
  std::vector<Vec3> points;
  bool closed = false;
  bool baseAnchored = false;  ///< q_0 on the ground
  bool topAnchored = false;   ///< q_N on the ground (a half ring has both feet down)

  std::size_t vertexCount() const { return points.size(); }
  std::size_t segmentCount() const {
    return points.size() < 2 ? 0 : (closed ? points.size() : points.size() - 1);
  }
};

/// Everything that sets a filament's motion.
struct FilamentParams {
  double circulation = 1000.0;     ///< Γ (m²/s)
  double coreRadius = 0.5;         ///< a (m)
  bool selfAdvection = true;       ///< false: static core, the wind only
  Vec3 wind{0.0, 0.0, 0.0};        ///< constant wind (m/s)
  std::vector<WindKeyframe> windKeyframes; ///< keyframed wind; empty: the constant `wind`
  TopMode top = TopMode::Tethered; ///< the top end when it is off the ground
  bool hasGround = true;           ///< false: free space (validation cases)
  GroundPlane ground;              ///< the plane the image filament is mirrored in
  double targetSegmentLength = 0;  ///< the healthy segment length (0: no remeshing)
  double splitAbove = 1.5;         ///< split segments longer than this × target
  double mergeBelow = 0.5;         ///< merge segments shorter than this × target
  double smoothingRate = 0.0;      ///< σ (1/s): the zig-zag's damping rate (CoreSmoothing.h); 0 = off

  /// δ² = e^{−3/2} a², the Rosenhead–Moore regularization (the paper's μ²).
  double delta2() const;
  /// The ambient wind at time t (AmbientWind.h: `wind`, or the keyframes' blend).
  Vec3 windAt(double t) const { return ambientWind(wind, windKeyframes, t); }
};

/// The flow the core (filament 0 of a coupled set, FilamentDynamics::stepCoupled) carries the
/// other filaments in, when that is not its thin-filament Biot–Savart velocity: the suction
/// vortices ride in the parent vortex's flow, its core law's swirl plus its own translation
/// (theory.md §2.8; implemented by ParentVortexFlow, Funnel/ParentVortexFlow.h).
class CoupledCoreFlow {
public:
  virtual ~CoupledCoreFlow() = default;
  /// Called before velocityAt, whenever the core has moved: the core `core` (its topology and
  /// ends) at the points `pts`, with its motion parameters `params` (Γ, δ², ground) and its own
  /// velocity `own` at every point (its Biot–Savart, LIA and image: velocity() without the
  /// wind, the smoothing and the other filaments' induction), at time t.
  virtual void prepare(const Filament &core, const std::vector<Vec3> &pts,
                       const FilamentParams &params, const std::vector<Vec3> &own, double t) = 0;
  /// The core's velocity at x (without the wind). Deterministic: a function of x and of what
  /// prepare was given.
  virtual Vec3 velocityAt(const Vec3 &x) const = 0;
};

/// A filament that blew up (a vertex not finite after a step): its message says where; the
/// caller that chose the step adds what to change (TornadoSimulation: time.dt or the core).
class FilamentBlowUp : public Error {
public:
  using Error::Error;
};

/// Computes velocities and advances a filament. Holds scratch space so that stepping does
/// not allocate once the vertex count is steady.
class FilamentDynamics {
public:
  explicit FilamentDynamics(const FilamentParams &params);

  const FilamentParams &params() const { return params_; }

  /// Moves the plane the image is mirrored in (on a terrain: the tangent plane under the base,
  /// recomputed every step). The normal is normalized; tf::Error when it is zero.
  void setGround(const GroundPlane &ground);

  /// Sets the anchored flags of f's ends: an end within `tolerance` of the ground is anchored.
  void anchorEnds(Filament &f, double tolerance) const;

  /// v at every vertex of `pts`, a polyline with f's topology and end conditions, with the
  /// wind at time t.
  void velocity(const Filament &f, const std::vector<Vec3> &pts, std::vector<Vec3> &out,
                double t = 0.0);

  /// The neighbours of vertex i used by LIA and the curvature: the image segment stands in
  /// for the missing neighbour of an anchored end. Returns false for a free end (its one-sided
  /// LIA is endLocalInductionVelocity, LocalInduction.h).
  bool neighbours(const Filament &f, const std::vector<Vec3> &pts, std::size_t i, Vec3 &prev,
                  Vec3 &next) const;

  /// The smoothing's velocity −(σ/16) D⁴q (CoreSmoothing.h) added to `out`, with f's end
  /// conditions: an anchored end mirrored in the ground, a free end free, a tethered top held.
  void addSmoothing(const Filament &f, const std::vector<Vec3> &pts, std::vector<Vec3> &out);

  /// One classical RK4 step of length dt of v plus the smoothing, then the ends put back on
  /// the ground, the finiteness check (throws tf::Error on a blow-up, naming the vertex and
  /// the time `t`) and remeshing.
  void step(Filament &f, double dt, double t = 0.0);

  /// The rate RK4 integrates at the points `pts` (f's topology): velocity() plus the smoothing.
  void rate(const Filament &f, const std::vector<Vec3> &pts, std::vector<Vec3> &out, double t);
  /// The rate at the start of the last step (its first RK4 stage, with the other filaments'
  /// induction in a coupled step): one per vertex of the step's starting polyline.
  const std::vector<Vec3> &startRate() const { return k1_; }

  /// The largest step RK4 is stable for on f as it is now (theory.md §2.4, "Stability"): the
  /// fastest Kelvin wave of the discretized filament, the zig-zag, turns at
  /// ω_i = (|Γ|/π) Λ_i / (ℓ₋ℓ₊) at vertex i (Λ_i the LIA's logarithm, ℓ± its segments; an
  /// anchored end with its image neighbour), and RK4 is stable for ω dt ≤ 2√2: returns
  /// kKelvinStepConstant / max_i ω_i, and at most 0.5/σ with the smoothing on (its accuracy
  /// limit, CoreSmoothing.h). Infinity for a static core or fewer than 3 vertices.
  double stableStep(const Filament &f) const;
  /// The same for filaments advected together (stepCoupled): the smallest of their own bounds
  /// and, for every pair, kKelvinStepConstant / ω_jk with ω_jk = |Γ_k| / (2π (d² + δ_k²)) the
  /// strain of filament k at filament j's nearest vertex (d the vertex-to-vertex distance).
  static double stableStepCoupled(const FilamentDynamics *const *dynamics,
                                  const Filament *const *filaments, std::size_t count);
  /// RK4's stability limit on the imaginary axis, |λ dt| ≤ 2√2 (the constant of stableStep;
  /// checked against the measured blow-up of the default scene's core, theory.md §2.4).
  static constexpr double kKelvinStepConstant = 2.8284271247461903;

  /// Splits segments longer than splitAbove × target and merges those shorter than
  /// mergeBelow × target. Returns true when the polyline changed.
  bool remesh(Filament &f) const;

  /// Adds to `out` the Biot–Savart velocity, at every vertex of `pts` (a polyline with f's
  /// topology and end conditions), of another filament: the polyline `source` (closed or
  /// open) of circulation `gamma` and regularization `delta2`, and of its image in this
  /// dynamics' ground plane (theory.md §2.8, suction vortices). A tethered top gets nothing (it
  /// moves with the wind), an anchored end the part along the ground; a static core
  /// (selfAdvection false) nothing at all.
  void addInducedVelocity(const Filament &f, const std::vector<Vec3> &pts,
                          const std::vector<Vec3> &source, bool sourceClosed, double gamma,
                          double delta2, std::vector<Vec3> &out);

  /// Adds to `out` the velocity of `flow` (prepared by the caller) at every vertex of `pts`,
  /// with addInducedVelocity's end rules: a tethered top gets nothing, an anchored end the
  /// part along the ground, a static core nothing at all.
  void addFlowVelocity(const Filament &f, const std::vector<Vec3> &pts,
                       const CoupledCoreFlow &flow, std::vector<Vec3> &out) const;

  /// The own velocity of filament f at `pts` for CoupledCoreFlow::prepare: `rate` (velocity()'s
  /// output at time t) less the wind (at an anchored end its part along the ground).
  void ownVelocity(const Filament &f, const std::vector<Vec3> &rate, double t,
                   std::vector<Vec3> &own) const;

  /// One classical RK4 step of length dt of `count` filaments advected together (theory.md
  /// §2.8): filament k moves with dynamics[k]'s velocity (its own Biot–Savart, LIA, image, wind)
  /// and smoothing plus the Biot–Savart velocity of every other filament and its image
  /// (addInducedVelocity, with that filament's Γ and δ²), all at the same RK4 stage; then each
  /// gets step()'s ending (ends on the ground, finiteness check, remeshing). With `coreFlow`,
  /// filament 0 (the core) moves the others by coreFlow's velocity instead (prepared at every
  /// stage with the core's stage points and own velocity), while they still move it by their
  /// Biot–Savart velocity. One filament alone moves as by step() (the same operations).
  /// `remeshAfter` false: everything but the remeshing (the caller remeshes, e.g. after
  /// interpolating on the step's own vertices).
  static void stepCoupled(FilamentDynamics *const *dynamics, Filament *const *filaments,
                          std::size_t count, double dt, double t = 0.0,
                          CoupledCoreFlow *coreFlow = nullptr, bool remeshAfter = true);

private:
  /// The end of a step: the anchored ends back on the ground, the finiteness check, remeshing.
  void finishStep(Filament &f, double dt, double t, bool remeshAfter = true);

  FilamentParams params_;
  std::vector<Vec3> image_, sourceImage_;
  std::vector<Vec3> k1_, k2_, k3_, k4_, stage_, d2_, own_;
};

} // namespace tf
