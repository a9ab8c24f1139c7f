// TwisterForge engine: the particles (theory.md §4): seeding, removal, RK2 advection, outputs.
//
// State, structure of arrays, in emission order (the oldest at the front):
//
//   x, y, z   double    position (m)
//   age       double    time since emission (s)
//   id        int64     ParticleId = step · P + i, i the index within its step, P = per_step +
//                       condensation_per_step + flame_per_step + smoke_per_step; the
//                       particle's kind is a function of it (ParticleSettings.h
//                       particleKindOfId: i mod P < per_step is dust, then condensation,
//                       flame, smoke), so the kinds take no state of their own
//   hint      int32 + float  the persistent hint (FlowField.h ParticleHint): the nearest core
//                       segment of the particle's last RK2 midpoint (−1: none yet) and a
//                       lower bound on its distance to the segments outside that segment's
//                       window. The next step's first closest-point search takes its result
//                       from the window when the bound, less the core's motion since
//                       (CoreMotion), proves it, and is seeded with the segment otherwise
//                       (ParticleKernels.h rk2MidpointStep): the results are bit for bit those
//                       without it. Moved with the particle by every compaction; none for a
//                       new or restored particle.
//   θ₀, F₀    float     only in a run with a fire (ParticleSettings.h fireEnabled): the
//                       initial temperature excess (K) and flame intensity of a flame or smoke
//                       particle (0 for the other kinds), from the noise at its seed
//                       (ParticleFire.h); its temperature and flame are closed forms of them
//                       and its age (theory.md §4.7).
//
// 48 bytes per particle (stateBytesPerParticle(); theory.md §8.1 allows 64), 56 with a fire
// (fireStateBytesPerParticle()). With a heightfield terrain (setTerrain) the hints are dropped
// and 24 bytes of positions before the step are kept instead: 64 bytes (a fire does not
// combine with a terrain: it would pass the 64). All arrays are reserved
// to the cap ("particles.max") up front, so stepping never allocates and the data pointers
// never change.
//
// One call of step(flow, n, dt, ground, domain) does, in this order:
//
//  1. Remove (a counting pass over host threads, then one stable compaction pass, so emission
//     order is kept); lifetime and cap are those of the particle's kind ("lifetime", "max" for
//     dust, "condensation_lifetime", "condensation_max" for condensation):
//     a. expired: age + dt > lifetime (+ dt/1000 for round-off), i.e. the particle would pass
//        its lifetime during this step. A particle therefore lives J = max(1, ⌊lifetime/dt +
//        10⁻³⌋) steps and never shows an age above the lifetime (+ dt/1000; unless
//        lifetime < dt);
//        flame_lifetime/flame_max and smoke_lifetime/smoke_max for flame and smoke;
//     b. out of the domain: below the ground plane (height < −groundTolerance), higher than
//        domain.top above it, or farther than domain.radius from the core's ground point
//        measured parallel to the ground (a cylinder standing on the ground around the base);
//        a non-finite position counts as out of the domain (and in stats().nonFinite);
//     c. make room: when a kind's survivors + new would exceed its cap, its oldest survivors
//        go first (the front of the arrays).
//  2. Seed the step's P indices i = 0..P−1 (per_step dust, then condensation_per_step
//     condensation, flame_per_step flame, smoke_per_step smoke), the first min(count, cap) of
//     each kind, at the back, with age 0 and
//     id = n · P + i, from the counter-based generator keyed by
//     (seed, n, i, stream) (CounterRandom.h), so the seeds depend on nothing but those.
//     A dust particle is seeded as "emit" says; a condensation particle as "core" with k = 1,
//     i.e. inside the funnel r < f(s) around a uniformly random arc length s of the whole core
//     (from the cloud base down to the ground):
//     "base": uniform in the disk of radius k · f(0) around the core's ground point (the
//             foot of the base vertex on the ground plane), in the ground plane:
//             ρ = k f(0) √u₀, θ = 2π u₁;
//     "core": s = L u₀ (L the core's arc length), the point c(s) and unit tangent t(s) of
//             the core's smooth curve (CoreCurve.h: the Catmull–Rom span j holding s, at
//             u = (s − s_j)/ℓ_j, which is where coreClosestPoint measures arc length s), then
//             uniform in the disk ρ < k f(s) perpendicular to t(s): ρ = k f(s) √u₁,
//             θ = 2π u₂. Such a seed's flow coordinates (FlowSample r, z) are (ρ, s) wherever
//             the closest point is unique (ρ below the radius of curvature).
//     A flame particle is seeded uniformly in the burning disk of radius fire_radius around
//     the core's ground point, in the ground plane (ρ = R √u₀, θ = 2π u₁, stream 0); a smoke
//     particle at the one of four such candidates (streams 0..3) where the flame noise n_F is
//     largest (where the fire burns hardest). Both get θ₀ and F₀ from the noise at the seed
//     point and time t_s = ⌊id / P⌋ · dt_core (ParticleFire.h; F₀ = 0 for smoke).
//     f is the snapshot's tabulated profile (FunnelFlow.h: profileAt), k is
//     "emit_radius_factor". The disk basis is Duff et al.'s branch-free orthonormal basis.
//  3. Advect every particle, the new ones included, by one RK2 midpoint step through the
//     snapshot: x ← x + dt · v(x + dt/2 · v(x)) (ParticleKernels.h), on the host threads or
//     the offload device; then, in a run with a fire, every flame and smoke particle rises by
//     its buoyancy over [age, age + dt] (ParticleFire.h fireBuoyantRise, on the host; the
//     device copy is pushed again); then age += dt for all.
//  4. With a heightfield terrain (setTerrain), every step x_before → x_after is checked
//     against it on the host (TerrainCollision.h) and the removed ones are compacted away.
//     With a sea (setSea), every particle below the water at the step's end is put back onto
//     it at its (x, y) on the host (Sea.h liftOntoSea; "slid" counts them).
//
// stepSubstepped(flow, n, dt, k, ...) is the same step over an interval dt of k core steps
// (TornadoSimulation: particles.step_interval): it seeds k · per_step and advects each particle
// by the substeps its own angular speed needs (ParticleKernels.h rk2SubstepStep, theory.md
// §4.4), the snapshot carried with the core's velocity when given.
//
// So after step n the newest particles have age dt and sit one step downstream of their
// seed point. Step indices must increase from call to call (ids stay unique); reset()
// empties the system and allows any index again.
//
// Partitioned over pieces (MPI ranks, Documentation/parallel.md; setPartition): a system that is
// piece p of P owns the particles whose ParticleId mod P == p, and only those: it seeds,
// advects and removes them, and nothing else. Every rule above stays global: seeding draws
// particle i of step n from (seed, n, i) whichever piece owns it, and the cap (1c) counts the
// particles of all pieces, through the partition's `sum` (a global sum, the filter's MPI
// AllReduce; the engine knows nothing of MPI): when the pieces' survivors of a kind plus its
// new ones exceed its cap, the D oldest survivors of that kind in the union go, i.e. its D
// smallest ParticleIds (dust first, then condensation, flame, smoke),
// found by a k-ary search on the id with one `sum` of kSearchWays counts per round (the
// particles are in id order on every piece). So the union of the pieces is, particle for
// particle, the serial system. The sum is called only while the cap can bind (an upper bound
// of the global count, exact after each reduction, says when it cannot): never in a run that
// stays below the cap. Every piece must make the same calls (the same steps) in the same order.
// Each piece reserves only its share of the cap, pieceReserve(cap, P) = ⌈cap/P⌉ plus a margin
// (1/8 of it and 1024) for the imbalance that losses cause; when a piece's particles outgrow it
// (losses independent of the id make that rare) its arrays grow by half, up to the cap, once:
// a reallocation outside the steady state, which changes no result.
//
// On the device the positions are resident for the system's life (ParticlePositionsOnDevice:
// allocated to the cap once); removal and seeding run on the host, which then pushes what
// they changed (from the first particle the compaction moved, or only the new ones) and pulls
// the positions after the advection, so both copies are equal between steps (output() and
// the next removal pass read the host copy; output()'s kernel reads the device copy).
#pragma once

#include "Funnel/FlowField.h"
#include "Core/GroundPlane.h"
#include "Particles/ParticleKernels.h"
#include "Particles/ParticleSettings.h"
#include "Terrain/TerrainSettings.h"
#include "Terrain/TerrainMesh.h"
#include "Terrain/Sea.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace tf {

/// The region particles must stay in (theory.md §4.2, the domain): a cylinder standing on the
/// ground plane around the core's ground point. The caller derives it (for example from
/// defaultParticleDomain) and may move it with the core every step.
struct ParticleDomain {
  double radius = 0.0;           ///< horizontal distance from the core's ground point (m), > 0
  double top = 0.0;              ///< height above the ground plane (m), > 0
  double groundTolerance = 1e-6; ///< how far below the plane (m) still counts as on it, >= 0
};

/// A suggested domain for a snapshot: radius = R + 2 f_max, top = H + f_max, with R the
/// largest horizontal distance of a core vertex from the core's ground point, H the largest
/// height of a core vertex above the ground, f_max the largest tabulated profile radius.
ParticleDomain defaultParticleDomain(const FlowField &flow, const GroundPlane &ground);

/// Per-particle output arrays (theory.md §4, §6), each of length count() (3·count() for vectors);
/// a null pointer is not written.
struct ParticleOutput {
  double *points = nullptr;         ///< positions, xyz interleaved
  double *velocity = nullptr;       ///< "Velocity", xyz interleaved (m/s)
  double *speed = nullptr;          ///< "Speed" (m/s)
  double *streamFunction = nullptr; ///< "StreamFunction" Ψ
  std::int64_t *id = nullptr;       ///< "ParticleId"
  double *age = nullptr;            ///< "Age" (s)
  double *r = nullptr;              ///< "RadialDistance", distance to the core's local axis (m)
  double *z = nullptr;              ///< "ArcLength", arc length along the core (m)
  std::uint8_t *kind = nullptr;     ///< "Kind" (ParticleKind: 0 dust, 1 condensation, 2 flame, 3 smoke)
  double *temperature = nullptr;    ///< "Temperature" (K): T_a + θ₀ e^{−age/τ} (theory.md §4.7)
  double *flame = nullptr;          ///< "Flame" (0..1): F₀ e^{−age/τ_F}
};

/// What the last step did.
struct ParticleStepStats {
  std::size_t expired = 0;    ///< removed by the lifetime (1a)
  std::size_t leftDomain = 0; ///< removed by the domain (1b), non-finite ones included
  std::size_t nonFinite = 0;  ///< of those, with a non-finite position
  std::size_t dropped = 0;    ///< removed to make room under the cap (1c)
  std::size_t seeded = 0;     ///< new particles (2)
  std::size_t hitTerrain = 0; ///< removed by the terrain pass (4, TerrainCollision.h)
  std::size_t slid = 0;       ///< put back on the terrain ("slide")
};

/// A copy of a particle system's state (a checkpoint of the run).
struct ParticleState {
  std::vector<double> x, y, z, age;
  std::vector<std::int64_t> id;
  std::vector<float> theta0, flame0; ///< the fire's scalars (empty without a fire)
  /// The persistent hints' segments (theory.md §4.4: a step's first sample comes from the last
  /// midpoint's span); empty when the run keeps no hints (a heightfield terrain).
  std::vector<std::int32_t> segment;
  std::int64_t lastStep = -1;
  std::size_t bytes() const {
    return (x.size() + y.size() + z.size() + age.size()) * sizeof(double) +
           id.size() * sizeof(std::int64_t) + (theta0.size() + flame0.size()) * sizeof(float) +
           segment.size() * sizeof(std::int32_t);
  }
};

/// The state of a whole run from the states of all pieces of a run split over pieces
/// (ParticlePartition), each taken at the same step: their particles together, in id order,
/// which is the order the whole run keeps them in. It is the whole run's state only when no
/// piece ever needed the others (its partition's `sum`): the cap never bound. tf::Error when
/// the states are of different steps, or an id repeats.
ParticleState mergePieceStates(const std::vector<const ParticleState *> &pieces);

/// The particles of one of a run's checkpoints (TornadoSimulation::checkpointParticles).
struct ParticleCheckpoint {
  long step = 0;
  ParticleState particles;
};

/// The whole run's checkpoint particles from those of every piece of a split run (each in
/// increasing steps): at each step that every piece has a checkpoint of, mergePieceStates of
/// theirs; a step that some piece lacks (its checkpoints thinned on another interval) is left
/// out. tf::Error as mergePieceStates.
std::vector<ParticleCheckpoint>
mergePieceCheckpoints(const std::vector<const std::vector<ParticleCheckpoint> *> &pieces);

/// Which particles a system owns when the run is split over pieces (MPI ranks).
struct ParticlePartition {
  int piece = 0;  ///< this system's piece, in [0, pieces)
  int pieces = 1; ///< how many pieces share the run, >= 1
  /// Sums `count` values element-wise over all pieces, in place (a global AllReduce): needed
  /// when pieces > 1 and the cap can bind; every piece calls it at the same points.
  std::function<void(std::int64_t *values, int count)> sum;
  /// The particles this piece reserves storage for; 0 (default): pieceReserve(cap, pieces).
  std::size_t reserve = 0;
};

/// The storage a piece of `pieces` reserves for a cap of `cap` particles: ⌈cap/pieces⌉ and a
/// margin of 1/8 of that plus 1024, at most the cap (the cap itself for one piece).
std::size_t pieceReserve(std::size_t cap, int pieces);

class ParticleSystem {
public:
  /// Validates the settings (tf::Error naming "particles.<key>"), resolves "particles.device"
  /// (tf::Error for "gpu" without offload or device) and reserves the state to the cap.
  /// `kernels` are the advection/evaluation loops: the funnel flow unless a test gives others.
  explicit ParticleSystem(const ParticleSettings &settings,
                          ParticleFlowKernels kernels = funnelFlowKernels());
  ~ParticleSystem();
  ParticleSystem(const ParticleSystem &) = delete;
  ParticleSystem &operator=(const ParticleSystem &) = delete;

  const ParticleSettings &settings() const { return settings_; }
  const ParticleExecution &execution() const { return execution_; }
  /// Overrides where the loops run (benchmarks, tests). Device in a build without offload
  /// runs the host loop; in an offload build without a device, the host fallback.
  void setExecution(const ParticleExecution &execution);

  /// Owns only the particles of one piece from now on (the rules above); the default is the
  /// whole run (one piece). tf::Error for piece outside [0, pieces), or pieces > 1 without
  /// `sum`. Call before the first step (it resets the system).
  void setPartition(const ParticlePartition &partition);
  const ParticlePartition &partition() const { return partition_; }
  /// Whether this system owns particle `id` (ParticleId mod pieces == piece).
  bool owns(std::int64_t id) const { return id % partition_.pieces == partition_.piece; }

  /// Empties the system; the next step may have any index.
  void reset();

  /// The state, to restore later (a checkpoint).
  ParticleState saveState() const;
  /// Puts back a saved state (of a system with the same settings): the next step must have
  /// an index larger than state.lastStep. tf::Error when it exceeds the cap.
  void restoreState(const ParticleState &state);

  /// One step (the rules above). `flow`: the snapshot the particles move through during the
  /// step (its core gives the base point and, for "core", the seeding tube); `step`: the
  /// step index n >= 0, larger than the previous call's; `dt` > 0: the particle substep (s);
  /// `ground`: the ground plane; `domain`: the removal region.
  void step(const FlowField &flow, std::int64_t step, double dt, const GroundPlane &ground,
            const ParticleDomain &domain);

  /// One particle step sized by need (theory.md §4, "Particle steps sized by need"): as
  /// step(), over an interval `dt` that spans `coreSteps` (>= 1) core steps: it seeds
  /// coreSteps · per_step particles (ids step · per_step + i, unique when the step indices
  /// advance by at least coreSteps), and each particle advances dt by the RK2 substeps its
  /// own angular speed needs (ParticleKernels.h rk2SubstepStep: max_turn, or the settings'
  /// fixedSubsteps). step() is this with the single substep of the old fixed stepping.
  /// `coreCarry` (may be null): the core's motion over the step, kCoreCarryStride doubles a
  /// vertex of the snapshot's core (ParticleKernels.h coreCarryAt), with which the snapshot is
  /// carried over the step (rk2SubstepStep).
  void stepSubstepped(const FlowField &flow, std::int64_t step, double dt, int coreSteps,
                      const GroundPlane &ground, const ParticleDomain &domain,
                      const double *coreCarry = nullptr);
  /// The substeps the last stepSubstepped() took, summed over this system's particles.
  std::int64_t lastSubsteps() const { return lastSubsteps_; }

  /// A heightfield terrain (null: none): "base" seeds are put on its surface (vertically
  /// under/over their point in the disk), and after the advection (3) a pass 4 checks every
  /// particle's step against it (TerrainCollision.h: removed, or slid onto it with "slide").
  /// The mesh must outlive the system. Keeps the positions before each step in scratch
  /// arrays reserved to the cap (24 bytes a particle: 64 bytes in all, theory.md §8.1).
  /// `moving`: a terrain series (TerrainSeries.h) whose view the owner sets to the step's end
  /// before each step (seeds and pass 4 then see that surface; TerrainCollision.h).
  void setTerrain(const TerrainMeshView *terrain, TerrainCollision mode, bool moving = false);
  /// A sea terrain (null: none; Sea.h) and the time of the next step's start: "base" seeds
  /// (the spray) are put on the water surface at that time, and after the advection every
  /// particle below the surface at the step's end (time + dt) is lifted onto it. The hints
  /// stay, their certificates lowered by the lift (lowerParticleHint). The field must outlive
  /// the system.
  void setSea(const SeaField *sea, double time) {
    sea_ = sea;
    seaTime_ = time;
  }

  std::size_t count() const { return x_.size(); }
  /// The cap: the most particles there can be (over all pieces), the sum of the kinds' caps.
  std::size_t capacity() const { return capacity_; }
  /// The cap of one kind (over all pieces).
  std::size_t capacity(ParticleKind kind) const { return kindCap_[int(kind)]; }
  /// The kind of particle i (of its id: ParticleSettings.h particleKindOfId).
  ParticleKind kind(std::size_t i) const { return particleKindOfId(id_[i], settings_); }
  /// How many of this system's particles are of `kind`.
  std::size_t count(ParticleKind kind) const;
  /// The particles this system has storage for: the cap, or a piece's share of it
  /// (pieceReserve; more after it grew).
  std::size_t reserved() const { return reserved_; }
  const ParticleStepStats &stats() const { return stats_; }
  /// The index of the last step, or −1 when none since construction or reset().
  std::int64_t lastStep() const { return lastStep_; }

  const double *x() const { return x_.data(); }
  const double *y() const { return y_.data(); }
  const double *z() const { return z_.data(); }
  const double *age() const { return age_.data(); }
  const std::int64_t *id() const { return id_.data(); }
  /// The persistent hints of the particles (FlowField.h ParticleHint; null with a terrain,
  /// which drops them).
  const ParticleHint *hints() const { return hintsKept() ? hints_.data() : nullptr; }
  /// The fire's scalars θ₀ (K) and F₀ of each particle (null without a fire).
  const float *theta0() const { return fire_ ? theta0_.data() : nullptr; }
  const float *flame0() const { return fire_ ? flame0_.data() : nullptr; }
  /// Whether the particles carry the fire's scalars (ParticleSettings.h fireEnabled).
  bool hasFire() const { return fire_; }

  /// Writes the per-particle outputs; the flow arrays are evaluated in `flow` (normally the
  /// snapshot at the output time, i.e. after the last step) at the current positions.
  void output(const FlowField &flow, const ParticleOutput &out) const;

  /// Bytes of state per particle, from the sizes of the element types (48: the persistent
  /// hint included; with a terrain 40 + the 24 bytes of positions before the step).
  static constexpr std::size_t stateBytesPerParticle() {
    return 3 * sizeof(double) + sizeof(double) + sizeof(std::int64_t) + sizeof(ParticleHint);
  }
  /// Bytes a particle carries more in a run with a fire: θ₀ and F₀ (theory.md §4.7).
  static constexpr std::size_t fireStateBytesPerParticle() { return 2 * sizeof(float); }
  /// Bytes of state held: the capacities of the state arrays times their element sizes.
  std::size_t stateBytes() const;

private:
  void collideAndCompact(int threads);
  /// Particle `from`'s state into slot `to` (the compactions; its hint too while hints are kept).
  void moveParticle(std::size_t to, std::size_t from);
  /// The state arrays cut to their first `kept` particles, then grown to n (within the cap:
  /// no reallocation); the new slots hold no hint.
  void resizeState(std::size_t kept, std::size_t n);
  /// Storage for `n` particles (the state kept; a new device copy, its contents to push).
  void reserveStorage(std::size_t n);
  /// Rule 2: the step's seeds this piece owns from slot `begin` on; `seeded` the seeds of
  /// each kind (all pieces).
  void seed(const FlowField &flow, std::int64_t step, const GroundPlane &ground,
            std::size_t begin, int coreSteps, double coreDt,
            const std::size_t seeded[kParticleKinds]);
  /// Rule 3's buoyancy: flame and smoke particles [0, n) rise over [age, age + dt]; false
  /// when nothing moved (no buoyancy, no particles).
  bool rise(double dt, std::size_t n, int threads);
  /// Of `survivors` here, how many of the oldest go to make room for `m` new particles of
  /// the whole run (rule 1c, over all pieces); `keep(i)` says whether particle i survives.
  template <class Keep>
  std::size_t dropForCap(int kind, std::size_t survivors, std::size_t m, std::int64_t step,
                         const Keep &keep);

  ParticleSettings settings_;
  ParticleFlowKernels kernels_;
  ParticleExecution execution_;
  std::size_t capacity_ = 0;
  std::size_t kindCap_[kParticleKinds] = {0, 0, 0, 0}; // the kinds' caps (capacity_ their sum)
  std::size_t reserved_ = 0; // storage, in particles (capacity_, or a piece's share)
  std::vector<double> x_, y_, z_, age_;
  std::vector<std::int64_t> id_;
  bool fire_ = false;                   // fireEnabled(settings_): θ₀, F₀ kept
  std::vector<float> theta0_, flame0_;  // the fire's scalars; empty (no storage) without one
  std::vector<ParticleHint> hints_; // persistent hints; empty with a terrain
  /// Whether the hints of the particles [0, count()) are kept; those hints, else null.
  bool hintsKept() const { return hints_.size() >= count(); }
  ParticleHint *keptHints() { return hintsKept() ? hints_.data() : nullptr; }
  CoreMotion motion_;               // the core's motion since the hints were recorded
  ParticlePositionsOnDevice device_;
  const TerrainMeshView *terrain_ = nullptr;
  TerrainCollision collision_ = TerrainCollision::Remove;
  bool terrainMoves_ = false; // the terrain's view changes between steps (setTerrain)
  std::vector<double> x0_, y0_, z0_; // positions before the step (terrain pass)
  const SeaField *sea_ = nullptr;
  double seaTime_ = 0.0; // the time of the next step's start (setSea)
  ParticleStepStats stats_;
  std::int64_t lastStep_ = -1;
  void stepImpl(const FlowField &flow, std::int64_t step, double dt, int coreSteps,
                bool substepped, const GroundPlane &ground, const ParticleDomain &domain,
                const double *coreCarry);
  std::int64_t lastSubsteps_ = 0;
  ParticlePartition partition_;
  std::int64_t globalBound_[kParticleKinds] = {0, 0, 0, 0}; // >= a kind's particles, all pieces
  std::vector<std::int64_t> oldestIds_; // scratch of dropForCap, reserved to reserved_
};

} // namespace tf
