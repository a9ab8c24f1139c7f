// TwisterForge engine: the scene file (SPEC §7, version 1).
//
// A Scene fully describes a run, so that the ParaView source, a pvpython script and the
// command line give the same tornado. Every member carries the default of SPEC §7; the JSON
// key it comes from is named beside it. parseScene() checks every key: an unknown key, a
// wrong type, or a value out of range throws tf::Error naming the key ("core.circulation")
// and the allowed range. Nothing is silently clamped.
#pragma once

#include "Vec.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tf {

/// "time": the time axis of a run.
struct TimeSettings {
  double dt = 1e-3;             ///< "dt": integration step of the core (s), > 0
  double frameInterval = 0.04;  ///< "frame_interval": time between output frames (s), a whole multiple of dt
  int frames = 100;             ///< "frames": number of output frames, frame k is at t = k * frame_interval
};

/// How the control points of "core.points" are turned into a curve.
enum class CurveInterpolation { Spline, Polyline };

/// What the top end of the core does (when it is not on the ground).
enum class TopMode { Tethered, Free };

/// "core": the vortex filament (SPEC §2).
struct CoreSettings {
  std::vector<Vec3> points;              ///< "points": control points, base first (>= 2, no two consecutive coincident)
  CurveInterpolation interpolation = CurveInterpolation::Spline; ///< "interpolation": "spline" | "polyline"
  bool closed = false;                   ///< "closed": a closed filament (ring); validation cases
  int segments = 64;                     ///< "segments": segments after arc-length resampling
  double circulation = 1000.0;           ///< "circulation": Gamma (m^2/s), nonzero, sign = sense of rotation
  double coreRadiusFraction = 5e-4;      ///< "core_radius_fraction": a / L (L = initial length)
  bool selfAdvection = true;             ///< "self_advection": false = static core (wind only)
  Vec3 wind{0.0, 0.0, 0.0};              ///< "wind": constant wind velocity (m/s)
  TopMode top = TopMode::Tethered;       ///< "top": "tethered" | "free"
};

enum class SwirlMode { BiotSavart, Local };

/// One profile keyframe: r = f(z) at a time.
struct ProfileKeyframe {
  double time = 0.0;            ///< "time" (s), keyframes strictly increasing in time
  std::vector<Vec2> profile;    ///< "profile": (z, r) pairs, z strictly increasing, r > 0, >= 2 pairs
};

/// "funnel": the stream-function flow around the core (SPEC §3).
struct FunnelSettings {
  double alpha = 50.0;                     ///< "alpha": stream function strength (m^2/s... see theory), > 0
  SwirlMode swirl = SwirlMode::BiotSavart; ///< "swirl": "biot_savart" | "local"
  std::vector<ProfileKeyframe> keyframes;  ///< "keyframes": at least one (default: one cone-like profile)
};

enum class EmitMode { Base, Core };
enum class DeviceMode { Auto, Cpu, Gpu };

/// "particles": seeding and advection (SPEC §4).
struct ParticleSettings {
  int perStep = 10;              ///< "per_step": particles seeded per step, >= 0
  int max = 150000;              ///< "max": particle cap, >= 0
  double lifetime = 30.0;        ///< "lifetime" (s), > 0
  std::uint64_t seed = 1;        ///< "seed": random seed, >= 0
  EmitMode emit = EmitMode::Base;///< "emit": "base" | "core"
  double emitRadiusFactor = 1.0; ///< "emit_radius_factor": k in r < k f(z), > 0
  DeviceMode device = DeviceMode::Auto; ///< "device": "auto" | "cpu" | "gpu"
};

enum class TerrainType { Plane, Heightfield };
/// What a particle whose step crosses a heightfield terrain does (TerrainCollision.h).
enum class TerrainCollision { Remove, Slide };

/// "terrain": the ground (SPEC §5). Flat ground z = 0 by default.
struct TerrainSettings {
  TerrainType type = TerrainType::Plane;  ///< "type": "plane" | "heightfield"
  Vec3 point{0.0, 0.0, 0.0};              ///< "point" (plane): a point of the plane
  Vec3 normal{0.0, 0.0, 1.0};             ///< "normal" (plane): normalized on load, nonzero
  std::string file;                       ///< "file" (heightfield): path, relative to the scene file's folder
  std::string array = "elevation";        ///< "array" (heightfield): elevation array name
  double simplifyError = 0.0;             ///< "simplify_error" (heightfield): vertical error ε (m) of the simplified TIN, >= 0; 0 keeps every sample
  TerrainCollision collision = TerrainCollision::Remove; ///< "collision" (heightfield): "remove" | "slide"
};

/// "debris": pieces with inertia carried by the tornado (Kernels/Debris.h). One-way coupled:
/// the flow moves the debris, the debris does not change the flow.
struct DebrisSettings {
  int count = 0;                ///< "count": pieces lying on the ground at t = 0, >= 0 (0: no debris)
  double mass = 0.5;            ///< "mass": mass of a piece (kg), > 0
  double size = 0.1;            ///< "size": diameter of a piece (m), > 0; frontal area pi size^2 / 4
  double dragCoefficient = 1.0; ///< "drag_coefficient": C_d of the quadratic drag law, >= 0
  double airDensity = 1.225;    ///< "air_density": rho of the air (kg/m^3), > 0
  double gravity = 9.81;        ///< "gravity": g (m/s^2), >= 0, pointing down (-z)
  double liftoffSpeed = 15.0;   ///< "liftoff_speed": wind speed (m/s) above which a resting piece lifts off, >= 0
  double restitution = 0.3;     ///< "restitution": e, normal rebound speed ratio, in [0, 1]
  double friction = 0.6;        ///< "friction": mu, Coulomb friction coefficient, >= 0
  bool emitAtCore = true;       ///< no "emit_center" given: the disk is centred under the core's base
  Vec3 emitCenter{0.0, 0.0, 0.0}; ///< "emit_center": centre of the emission disk (its foot on the ground)
  double emitRadius = 100.0;    ///< "emit_radius": radius of the emission disk on the ground (m), > 0
  std::uint64_t seed = 1;       ///< "seed": random seed of the emission, >= 0
};

/// Where the solid pieces come from.
enum class SolidsSource { None, House, File };

/// "solids": rigid pieces (planks, walls, roofs) held by breakable joints (Kernels/Solids.h).
struct SolidsSettings {
  SolidsSource source = SolidsSource::None; ///< "source": "none" | "house" | "file"
  std::string file;                   ///< "file" (source "file"): a .vtp of separate pieces, relative to the scene file
  Vec3 position{60.0, 0.0, 0.0};      ///< "position" (house): centre of the house's floor (its foot on the ground)
  Vec3 houseSize{6.0, 4.0, 3.0};      ///< "house_size" (house): width (x), depth (y), wall height (z) in m
  double plankThickness = 0.05;       ///< "plank_thickness" (house): m, > 0
  double plankHeight = 0.25;          ///< "plank_height" (house): height of a wall plank (m), > 0
  double density = 500.0;             ///< "density": of the pieces (kg/m^3), > 0 (wood: 400-700)
  double dragCoefficient = 1.2;       ///< "drag_coefficient": C of the per-face pressure law, >= 0
  double airDensity = 1.225;          ///< "air_density": rho (kg/m^3), > 0
  double gravity = 9.81;              ///< "gravity": g (m/s^2), >= 0
  double jointBreakingForce = 20000.0; ///< "joint_breaking_force": a joint breaks above this load (N), > 0
  bool anchorToGround = true;         ///< "anchor_to_ground": pieces touching the ground are jointed to it
  double friction = 0.6;              ///< "friction": Bullet's friction coefficient, >= 0
  double restitution = 0.1;           ///< "restitution": Bullet's restitution, in [0, 1]
};

struct Scene {
  int version = 1;               ///< "version": must be 1
  std::string name;              ///< "name": free text, ignored by the engine (kept for round trips)
  std::string description;       ///< "description": free text, ignored by the engine
  TimeSettings time;
  CoreSettings core;
  FunnelSettings funnel;
  ParticleSettings particles;
  TerrainSettings terrain;
  DebrisSettings debris;
  SolidsSettings solids;
};

/// The scene with every default (core points and funnel keyframes included).
Scene defaultScene();

/// Parses and validates a scene document. `baseDir` resolves relative file paths.
/// Throws tf::Error naming the key and its allowed range.
Scene parseScene(const std::string &jsonText, const std::string &baseDir = "");

/// Reads a scene file (throws tf::Error when it is missing or unreadable, or bad).
Scene loadSceneFile(const std::string &path);

/// Checks a Scene built in code (the ParaView properties) with the same rules as parseScene.
void validateScene(const Scene &scene);

/// The memory the particles of a run may take once the cap is reached: particles.max × (48 bytes
/// of simulation state + 128 bytes of output arrays); with a heightfield terrain the state is 64
/// bytes (the persistent hints give way to the positions before the step, Particles.h).
/// validateScene() rejects more than kParticleMemoryCapBytes; TornadoSimulation also checks it
/// against the physical memory.
double particleMemoryBytes(const ParticleSettings &particles,
                           TerrainType terrain = TerrainType::Plane);
constexpr double kParticleMemoryCapBytes = 8.0 * 1024 * 1024 * 1024;

/// The core's RK4 stability limit (Documentation/reliability.md): the largest time.dt for which
/// ω·dt <= kStabilityConstant, ω = |Γ|/(4π) (π/ℓ)² max(ln(ℓ/a), 1) the frequency of the shortest
/// waves on the core, ℓ = L/N its segment length, a its core radius (L the length of the
/// resampled core). Infinite for a static core (self_advection false). validateScene() rejects
/// a larger dt. Throws tf::Error when the core's points cannot be resampled.
struct StabilityLimit {
  double segmentLength = 0.0; ///< ℓ (m)
  double coreRadius = 0.0;    ///< a (m)
  double omega = 0.0;         ///< ω (rad/s)
  double dtMax = 0.0;         ///< kStabilityConstant / ω (s)
};
StabilityLimit stabilityLimit(const Scene &scene);
constexpr double kStabilityConstant = 4.0;

/// The range checks of the "debris" and "solids" sections alone (tf::Error naming the key).
void validateDebrisSettings(const DebrisSettings &debris);
void validateSolidsSettings(const SolidsSettings &solids);

/// Writes a scene as a version-1 JSON document that parseScene reads back to an equal Scene.
std::string sceneToJson(const Scene &scene);

} // namespace tf
