// TwisterForge engine: one run of a scene, frame by frame.
//
// The object the command line and the ParaView source both drive: it builds the core from
// the scene (arc-length resampling, core radius a = core_radius_fraction × initial length,
// anchored ends, the ground plane), the funnel profile keyframes and the particle system,
// and advances them by whole substeps. Frame k is at t = k · frame_interval, reached after
// k · (frame_interval / dt) substeps. Advancing to a later frame continues from the current
// state; to an earlier one restarts from the latest checkpoint before it (or t = 0):
// checkpoints of the whole state are kept every `checkpointEvery` frames, within a memory
// budget (when it is exceeded, every other checkpoint is dropped and the interval doubles).
//
// One substep n (t = n·dt) is, in this order:
//   1. the flow snapshot of the current core and the profile blended at t (FunnelFlow.h);
//   2. when n is a particle step (every k = particles.step_interval / dt core steps, counted
//      from each frame, the last of a frame cut short), the particle step n through it over
//      its k core steps (Particles.h stepSubstepped: removal, seeding, RK2 substeps sized by
//      each particle's need, theory.md §4);
//   3. the debris step (Debris.h) and the solids' Bullet step (Solids.h) through the same
//      snapshot, when the scene has them (one-way coupling: they do not act on the flow);
//   4. the core to n + 1 (advanceCores): the core takes RK4 steps (Filament.h; its smoothing
//      part of the velocity, CoreSmoothing.h) of its own length m · dt, m chosen from the
//      stability bound at the start of each (theory.md §2.4, "The core's own step"; every frame
//      ends one); at an instant inside one the core is the cubic Hermite interpolation of its
//      ends. Then the base follows the terrain and the frames' first normal is carried to the
//      new first tangent (FilamentFrames.h: CoreFrameReference).
// The debris and the solids rest on the ground surface (groundSurface(): the plane, or the
// heightfield's TerrainSurface); the debris is emitted at t = 0 (and at every restart) in its disk on the ground,
// or at the points given by setDebrisPoints(); the solids are rebuilt from their pieces at
// t = 0. A run with solids keeps no checkpoints (Bullet's state cannot be saved): going back
// in time restarts it from t = 0, which gives the same frames bit for bit.
// The particles thus move through the core frozen at the start of each particle step (carried
// with the core's velocity when the step spans several core steps, theory.md §4.4), a first
// order splitting in time of the core and particle motions whose error is O(dt) per unit
// time with a constant proportional to the core's speed (the core moves a few cm per substep).
// A closed core (a ring, for validation) has no funnel: no flow and no particles.
//
// Terrain (theory.md §2, §5): the ground is a GroundSurface, a PlaneSurface for "plane" (the
// image plane is that plane, fixed) or a TerrainSurface for "heightfield". On a heightfield,
// the image plane is the tangent plane of the surface under the base, recomputed after every
// core step (and at t = 0 and after a restart), and after each core step the base is put back
// onto the surface vertically (z = h(x, y)); the particles are seeded on the surface and
// checked against it every step (Particles.h, TerrainCollision.h). A "sea" (Sea.h, theory.md
// §5.10) is a ground that moves: a SeaSurface set to the current time after every core step
// (and at t = 0 and after a restart); the base is put back onto the water, z = h(x, y, t), and
// the image plane is the tangent plane of the water under the base at that time, as on a
// heightfield; the "base" seeds (the spray) lie on the water at the particle step's start and
// every particle under the water at its end is lifted onto it (Particles.h setSea); the debris
// floats on it. Solids are not allowed on a sea (validateScene).
// A heightfield of several frames (a terrain series, TerrainSeries.h, theory.md §5.11) is a
// ground that moves too: a MovingTerrain set to the current time after every core step, the
// base and the image plane on it as on the sea; the particle pass (seeds and collisions) runs
// against the surface at the particle step's end, the debris against the surface at its
// step's end. Solids are not allowed on it.
#pragma once

#include "Bodies/Debris.h"
#include "Core/Filament.h"
#include "Core/FilamentFrames.h"
#include "Funnel/FlowField.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/ParentVortexFlow.h"
#include "Particles/ParticleDensity.h"
#include "Particles/Particles.h"
#include "Funnel/ProfileKeyframes.h"
#include "Scene/Scene.h"
#include "Bodies/Solids.h"
#include "Terrain/Sea.h"
#include "Terrain/Terrain.h"
#include "Terrain/TerrainSeries.h"

#include <functional>
#include <memory>
#include <vector>

namespace tf {

/// The funnel flow around a given core for a scene at a time, without running anything: for
/// a core read back from the Core output (its points, its CoreRadius field data) — the
/// TornadoVelocity filter's path when it is connected to a Tornado source.
class CoreFlowSnapshot {
public:
  /// Validates the scene; throws tf::Error for a closed core or bad input.
  /// `suctionPoints`: the suction vortices' points (theory.md §2.8; the Core output's
  /// VortexId 1.. lines), each of >= 2 points; empty: none.
  CoreFlowSnapshot(const Scene &scene, const std::vector<Vec3> &corePoints, double coreRadius,
                   double time, const std::vector<std::vector<Vec3>> &suctionPoints = {});
  const FlowField &flow() const { return flow_; }

private:
  ProfileKeyframes profile_;
  FlowFieldStorage storage_;
  FlowField flow_;
};

class TornadoSimulation {
public:
  /// Validates the scene (tf::Error on any bad value) and builds the initial state. For a
  /// "heightfield" terrain, `terrain` is the triangulated surface (built by the caller, e.g.
  /// from a .vti read by the VTK layer or the ParaView source's Terrain input); when null,
  /// the engine reads terrain.file itself, which it can for a .csv of x,y,z points only.
  /// tf::Error when the core's base lies outside the terrain or a vertex starts below it.
  explicit TornadoSimulation(const Scene &scene,
                             std::shared_ptr<const TerrainSurface> terrain = nullptr);

  /// The terrain of a scene, triangulated (null for "plane"): reads terrain.file when it is
  /// a .csv; tf::Error naming terrain.file for another format (read those with the VTK layer).
  static std::shared_ptr<const TerrainSurface> loadTerrain(const Scene &scene);

  /// The heightfield terrain, or null for a plane (a series: its frames; terrainMesh() is the
  /// surface now).
  const TerrainSurface *terrain() const { return terrain_.get(); }
  /// The heightfield terrain's surface at the current time (null for a plane or a sea).
  const TerrainMeshView *terrainMesh() const {
    return moving_ ? &moving_->mesh() : terrain_ ? &terrain_->mesh() : nullptr;
  }
  /// The terrain series at the current time (null unless the heightfield has several frames).
  const MovingTerrain *movingTerrain() const { return moving_.get(); }
  /// True when the ground moves with time (a sea or a terrain series).
  bool groundMoves() const { return sea_ || moving_; }
  /// The sea terrain at the current time (null unless terrain.type is "sea").
  const SeaSurface *sea() const { return sea_.get(); }

  const Scene &scene() const { return scene_; }
  int frameCount() const { return scene_.time.frames; }
  /// The frame whose time is nearest to t, within [0, frames − 1].
  int frameAt(double t) const;

  long step() const { return step_; }
  double time() const { return double(step_) * dt_; }

  /// Back to t = 0 (checkpoints are kept).
  void reset();

  /// Splits the particles over pieces (MPI ranks): this run then owns only the particles of
  /// one piece (ParticleSystem::setPartition; Documentation/parallel.md). Back to t = 0, the
  /// checkpoints dropped. No effect on a scene without funnel.
  void setParticlePartition(const ParticlePartition &partition);

  /// Makes this run of one piece of a split run the whole run, at its current state: its
  /// particles become `whole` (mergePieceStates of every piece's particles at this state), its
  /// partition one piece; its checkpoints keep their core and take the whole run's particles
  /// from `checkpoints` (mergePieceCheckpoints of every piece's checkpointParticles()), those
  /// of a step `checkpoints` lacks are dropped. It then goes on — back in time too — as a run
  /// that was never split, bit for bit when no piece ever needed the others' counts
  /// (mergePieceStates). tf::Error unless the run is at a whole frame and `whole` is of its
  /// particles' step. No effect on a scene without funnel.
  void adoptWholeParticles(const ParticleState &whole,
                           std::vector<ParticleCheckpoint> checkpoints = {});
  /// The particles of this run's checkpoints, in increasing steps (a piece's: its own).
  std::vector<ParticleCheckpoint> checkpointParticles() const;

  /// The core's history step by step: after every time.dt from t = 0, the core's points, the
  /// suction vortices' points and the carried frame, as the core's own steps leave them.
  struct CoreTape {
    struct State {
      std::vector<Vec3> core;
      std::vector<std::vector<Vec3>> suction;
      CoreFrameReference frame;
    };
    std::vector<State> states; ///< states[n − 1]: after step n, contiguous from step 1
    std::size_t bytes = 0;
    std::size_t maxBytes = 0; ///< recording stops at this size
  };
  /// Records the core's history into coreTape() while the run advances from t = 0 (the steps
  /// in order, each once; back in time and forward again it goes on where it stopped), within
  /// `maxBytes`. On every ground (a plane, a terrain, a terrain series, the sea): the ground's
  /// state is a function of the time and the core's base, set again on replay.
  void recordCoreTape(std::size_t maxBytes);
  /// The tape recorded so far (null when not recording).
  std::shared_ptr<const CoreTape> coreTape() const { return tape_; }
  /// Replays `tape` — of a run of the same core: the same scene less what the core does not
  /// feel (coreOnlyScene), recordCoreTape — instead of taking the core's own steps, up to its
  /// last whole frame: the same states, bit for bit, without the core's RK4 steps (the
  /// particles in parts, Documentation/user-guide.md); after each replayed step the ground
  /// follows the time and the recorded base (followTerrain), as after the core's own step.
  /// Beyond its last whole frame the run takes its own steps. Call at t = 0 (tf::Error
  /// otherwise); null: none.
  void setCoreTape(std::shared_ptr<const CoreTape> tape);

  /// Checkpoints every `everyFrames` frames (>= 1) within `budgetBytes` of memory (0: none).
  /// Defaults: every 10 frames, 256 MiB.
  void setCheckpointPolicy(int everyFrames, std::size_t budgetBytes);
  std::size_t checkpointCount() const { return checkpoints_.size(); }
  /// Memory held by the checkpoints (never above the budget).
  std::size_t checkpointBytes() const;
  /// The frame the last advanceTo() started from (0, a checkpoint's, or the current one).
  int lastStartFrame() const { return lastStartFrame_; }

  /// Called before every substep with the fraction of the advance done (0 first, then
  /// increasing; 1 once at the end of a finished advance); returning false aborts the advance.
  using Progress = std::function<bool(double fraction)>;
  /// Called after every whole frame the advance completes short of its target, with that
  /// frame; returning false stops the advance there (a time budget: Documentation/user-guide.md).
  using FrameDone = std::function<bool(int frame)>;

  /// Advances to `frame` (restarting first if it lies in the past). Returns true when the
  /// state is at `frame`. Returns false when the progress callback aborted (the state is then
  /// a consistent substep short of the frame: every particle, the core and the bodies at the
  /// same substep) or when `frameDone` stopped it (the state is at a whole frame,
  /// currentFrame()); either way a later call continues from it, bit for bit as an
  /// uninterrupted advance. Throws tf::Error on a filament blow-up.
  bool advanceTo(int frame, const Progress &progress = nullptr,
                 const FrameDone &frameDone = nullptr);
  /// Whether the state is at a whole frame, and which (the last whole frame reached).
  bool atFrame() const { return step_ % substeps_ == 0; }
  int currentFrame() const { return int(step_ / substeps_); }

  const Filament &core() const { return core_; }
  const FilamentDynamics &dynamics() const { return dynamics_; }
  double coreRadius() const { return dynamics_.params().coreRadius; }
  double initialLength() const { return initialLength_; }

  /// Velocity of every core vertex at the current time (with the suction vortices' induction).
  std::vector<Vec3> coreVelocity();

  /// The suction vortices (theory.md §2.8): secondary filaments orbiting inside the core of
  /// maximum wind, advected together with the core (none without core.suction_vortices).
  const std::vector<Filament> &suctionVortices() const { return suction_; }
  /// The velocity of every vertex of suction vortex k (the core's and the others' induction
  /// included), and its frames, curvature and arc length.
  std::vector<Vec3> suctionVelocity(std::size_t k);
  FilamentGeometry suctionGeometry(std::size_t k) const;
  /// The motion parameters of the suction vortices: the core's, with Γ_s = fraction × Γ and a
  /// free top (theory.md §2.8).
  static FilamentParams suctionParams(const Scene &scene, const FilamentParams &core);
  /// The suction vortices of `core` at the start (theory.md §2.8): copies of it offset by
  /// R(z) = suction_radius · κ f_0(z) along directions at equal angles in its frames, the base
  /// on the ground when the core's is.
  static std::vector<Filament> initialSuctionVortices(const Scene &scene, const Filament &core,
                                                      const FilamentDynamics &dynamics,
                                                      const CoreFrameReference &frame,
                                                      const ProfileKeyframes &profile);
  /// Frames, curvature and arc length of the current core; the first normal is the one carried
  /// in time with the core (FilamentFrames.h), so the frames never jump from frame to frame.
  FilamentGeometry coreGeometry() const { return filamentGeometry(core_, dynamics_, &frame_); }
  /// The first segment's normal carried in time (state of the run, kept in its checkpoints).
  const CoreFrameReference &coreFrameReference() const { return frame_; }

  /// Whether the scene has a funnel (an open core).
  bool hasFunnel() const { return particles_ != nullptr; }
  /// The flow snapshot of the current state (the funnel flow around the current core, the
  /// profile at the current time). Throws tf::Error for a scene without funnel.
  const FlowField &flow();
  const ProfileKeyframes &profile() const { return profile_; }
  /// The region the particles must stay in now (Particles.h; with a terrain its top raised by
  /// the relief and no ground tolerance: the terrain pass removes what goes under it).
  /// Throws tf::Error for a scene without funnel.
  ParticleDomain particleDomain();
  /// The box of the Density output (theory.md §4.5): the bounds of particleDomain(), its foot
  /// lowered by the terrain's relief.
  DensityBox densityBox();
  /// The particles (null for a scene without funnel).
  const ParticleSystem *particles() const { return particles_.get(); }
  ParticleSystem *particles() { return particles_.get(); }

  /// The debris (null without "debris.count" > 0 or debris points) and the solids (null for
  /// solids.source "none").
  const DebrisSystem *debris() const { return debris_.get(); }
  const SolidsSystem *solids() const { return solids_.get(); }
  /// The ground as a surface (the plane, or the terrain); the debris and the solids collide
  /// with it.
  const GroundSurface &groundSurface() const { return *ground_; }
  /// Debris at these points instead of the emission disk (an input point set): a point within
  /// 1 mm of the ground rests on it, a point above it starts falling from rest. Restarts.
  void setDebrisPoints(std::vector<Vec3> points);
  /// The solid pieces (an input vtkPolyData, or solids.source "file" read by the VTK layer);
  /// replaces the house of solids.source "house". Restarts the run.
  void setSolidPieces(std::vector<SolidPiece> pieces);

  /// The core's own step (theory.md §2.4, "The core's own step"): the core (with its suction
  /// vortices) takes RK4 steps of m · time.dt, m the largest divisor of the frame's substeps
  /// that keeps the step within kCoreStepSafety × the stability bound
  /// (FilamentDynamics::stableStepCoupled) and starts on a multiple of m within the frame;
  /// the time.dt instants in between are cubic Hermite interpolations of the step's ends.
  /// `maxSubsteps` caps m (1: a core step every time.dt, the stepping before; 0: no cap, the
  /// default). Back to t = 0, the checkpoints dropped.
  void setCoreStepLimit(int maxSubsteps);
  int coreStepLimit() const { return coreStepLimit_; }
  /// m of the core step in progress or last taken (1 before the first).
  int coreSubsteps() const { return coreSubsteps_; }
  /// Core steps taken since construction (of any length).
  long coreStepCount() const { return coreStepCount_; }
  /// The fraction of the stability bound the core's own step may use.
  static constexpr double kCoreStepSafety = 0.5;

  /// The core's motion parameters for a scene whose core radius is `coreRadius`.
  static FilamentParams filamentParams(const Scene &scene, double coreRadius);

private:
  struct Checkpoint {
    long step = 0;
    Filament core;
    CoreFrameReference frame;
    ParticleState particles;
    DebrisState debris;
    std::vector<Filament> suction;
    std::size_t bytes() const {
      std::size_t suctionBytes = 0;
      for (const Filament &f : suction)
        suctionBytes += f.points.size() * sizeof(Vec3) + sizeof(Filament);
      return core.points.size() * sizeof(Vec3) + particles.bytes() + sizeof(Checkpoint) +
             suctionBytes +
             debris.position.size() * (2 * sizeof(Vec3) + 3 * sizeof(double) + 9);
    }
  };
  /// Rebuilds the debris and the solids at t = 0.
  void resetBodies();
  void saveCheckpoint();
  void restoreLatestCheckpoint(long beforeOrAt);
  /// On a heightfield: the base back on the surface, and the image plane to its tangent plane.
  void followTerrain();
  /// How far the ground rises above its lowest point: a heightfield's z range, twice a sea's
  /// Σ a_k, 0 for a plane.
  double relief() const;
  /// The velocity of filament k of the coupled set (0 the core, k >= 1 suction vortex k − 1).
  void coupledVelocity(std::size_t k, std::vector<Vec3> &out);
  /// The rate the core step integrates for filament k: coupledVelocity plus the smoothing
  /// (FilamentDynamics::addSmoothing). The particles' carry takes its end slopes from it
  /// (theory.md §4.4): the velocity alone misses the smoothing's part of the displacement.
  void coupledRate(std::size_t k, std::vector<Vec3> &out);
  /// One core step: the core alone, or with the suction vortices (FilamentDynamics::stepCoupled).
  void stepCores();
  /// What to change when the core blew up: time.dt when the core had to take it above its
  /// stable step (coreStableStep_), the core's settings otherwise.
  std::string coreStepAdvice() const;
  /// The cores from step_ to step_ + 1: a core step of one time.dt, or the start of a longer
  /// one (theory.md §2.4) and its interpolation at step_ + 1, or its end.
  void advanceCores();
  /// The snapshot of the flow of the current state into `storage`: the core now, its fields (profile, wind, turbulence) at `fieldTime`.
  FlowField buildFlow(FlowFieldStorage &storage, double fieldTime);
  /// The time of the fields of the snapshot of a particle step of `spans` core steps from now.
  double particleFieldTime(int spans) const;
  /// The pending particle step's suction vortices moved to the step's middle (`H` its length).
  void holdSuctionAtMiddle(double H);
  /// The particle domain of a snapshot of the current state.
  ParticleDomain particleDomainOf(const FlowField &f) const;
  /// The particle step of pendingStep_, the core now at its end: the core's carry from its
  /// start and end (the cubic of theory.md §4.4), then the step.
  void finishParticleStep();
  /// m for a core step starting now (see setCoreStepLimit).
  int chooseCoreSubsteps();
  /// The core and the suction vortices into coupledDynamics_ / coupledFilaments_ (their
  /// capacity kept: no allocation per step).
  void gatherCoupled();
  /// The coupled rate (velocity, smoothing, the other filaments' induction) of every filament
  /// at the points `pts` at time t.
  void coupledRates(const std::vector<std::vector<Vec3>> &pts, double t,
                    std::vector<std::vector<Vec3>> &out);

  Scene scene_;
  double initialLength_ = 0.0; // set while initialPoints_ is built: declared before it
  std::vector<Vec3> initialPoints_;
  double dt_ = 0.0;
  int substeps_ = 1;
  int particleSteps_ = 1; // core steps a particle step spans (particles.step_interval / dt)
  // A particle step of several core steps (theory.md §4.4) is taken when the core has reached
  // its end: its snapshot, domain, ground and the core's points and velocity at its start are
  // kept from pendingStep_ (−1: none) over its pendingSpans_ core steps.
  long pendingStep_ = -1;
  int pendingSpans_ = 0;
  double pendingTime_ = 0.0;
  FlowFieldStorage particleFlowStorage_;
  FlowField particleFlow_;
  // Whether the snapshot's fields change in time (several profile keyframes, wind keyframes or
  // turbulence): then a one-core-step particle step takes its own snapshot (particleFieldTime).
  bool fieldVaries_ = false;
  ParticleDomain pendingDomain_;
  GroundPlane pendingGround_;
  std::vector<Vec3> coreVelocity_, coreVelocityEnd_, coreStartPoints_; // scratch, kept
  std::vector<double> coreCarry_; // the carry of the step (ParticleKernels.h kCoreCarryStride)
  std::shared_ptr<const TerrainSurface> terrain_;
  std::shared_ptr<SeaSurface> sea_; // the sea, set to the current time by followTerrain
  std::shared_ptr<MovingTerrain> moving_; // a terrain series now, set by followTerrain
  std::shared_ptr<const GroundSurface> ground_;
  FilamentDynamics dynamics_;
  Filament core_;
  CoreFrameReference frame_; // the frames' first normal, carried with the core
  std::vector<Filament> suction_, initialSuction_; // the suction vortices (theory.md §2.8)
  std::vector<FilamentDynamics> suctionDynamics_;
  // The parent vortex's flow that carries the suction vortices (theory.md §2.8), and the
  // pointer lists of the coupled step (kept: no allocation per step).
  std::unique_ptr<ParentVortexFlow> parentFlow_;
  std::vector<FilamentDynamics *> coupledDynamics_;
  std::vector<Filament *> coupledFilaments_;
  std::vector<Vec3> ownVelocity_;
  ProfileKeyframes profile_;
  std::unique_ptr<ParticleSystem> particles_;
  std::unique_ptr<DebrisSystem> debris_;
  std::vector<Vec3> debrisPoints_;
  bool hasDebrisPoints_ = false;
  std::unique_ptr<SolidsSystem> solids_;
  std::vector<SolidPiece> solidPieces_;
  bool hasSolidPieces_ = false;
  FlowFieldStorage flowStorage_;
  FlowField flow_;
  long flowStep_ = -1; // the step flow_ was built at (−1: none)
  std::vector<Checkpoint> checkpoints_; // increasing steps
  int checkpointEvery_ = 10;            // frames
  std::size_t checkpointBudget_ = std::size_t(256) << 20;
  int lastStartFrame_ = 0;
  long step_ = 0;
  // The core step in progress (theory.md §2.4): from coreStepStart_ to coreStepEnd_ (−1: none),
  // every filament's (0 the core, k the suction vortex k − 1) points and rates at both ends on
  // the step's vertices, and its ends remeshed.
  int coreStepLimit_ = 0;
  int coreSubsteps_ = 1;
  double coreStableStep_ = -1.0; // kCoreStepSafety × the bound at the last choice (−1: not measured)
  long coreStepCount_ = 0;
  long coreStepStart_ = 0, coreStepEnd_ = -1;
  std::vector<std::vector<Vec3>> coreP0_, coreP1_, coreV0_, coreV1_;
  std::vector<Filament> coreEnd_;
  std::shared_ptr<CoreTape> tape_;                 // being recorded (recordCoreTape)
  std::shared_ptr<const CoreTape> replay_;         // replayed (setCoreTape)
  /// The state after step step_ + 1 from the replayed tape, when it has it; false otherwise.
  bool replayCoreStep();
  /// Appends the state after step step_ to the tape being recorded, when it is the next one.
  void recordCoreStep();
};

} // namespace tf
