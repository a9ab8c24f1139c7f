// TwisterForge engine: the scene file (Documentation/scene-file.md, version 1).
//
// A Scene fully describes a run, so that the ParaView source, a pvpython script and the
// command line give the same tornado. Its sections' settings live with their physics
// (Core/CoreSettings.h, Funnel/, Particles/, Terrain/, Bodies/); every key is described once in
// Scene/SceneKeys.h, which drives the reader, the validator and the writer. parseScene() checks every key: an unknown key, a
// wrong type, or a value out of range throws tf::Error naming the key ("core.circulation")
// and the allowed range. Nothing is silently clamped.
#pragma once

#include "Bodies/BodiesSettings.h"
#include "Core/CoreSettings.h"
#include "Funnel/FunnelSettings.h"
#include "Particles/ParticleSettings.h"
#include "Terrain/TerrainSettings.h"
#include "Vec.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tf {

/// "time": the time axis of a run.
struct TimeSettings {
  double dt = 1e-3;             ///< "dt": integration step of the core (s), > 0
  double frameInterval = 0.04;  ///< "frame_interval": time between output frames (s), a whole multiple of dt
  int frames = 150;             ///< "frames": number of output frames, frame k is at t = k * frame_interval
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

/// `scene` without what the core does not feel (the coupling is one-way: theory.md §2.4): no
/// particles of any kind, no debris, no solids. Its core is the scene's, bit for bit, at the
/// cost of the core alone.
Scene coreOnlyScene(const Scene &scene);

/// The reference of the particles' accuracy (theory.md §4.4; the frame bench's error figures
/// and their tests): `scene` with core steps of time.dt / m, m = max(1, ⌊time.dt / (1/8 ms)⌋),
/// the particles' RK2 substeps of about 1/16 ms in every one (the snapshot held over 1/8 ms
/// only), no emission, debris or solids (neither moves the particles). Its core is the
/// scene's core on the finer time axis.
Scene particleReferenceScene(const Scene &scene);

/// Checks a Scene built in code (the ParaView properties) with the same rules as parseScene.
void validateScene(const Scene &scene);

/// The memory the particles of a run may take once the cap is reached: particles.max × (48 bytes
/// of simulation state + 128 bytes of output arrays); with a heightfield terrain the state is 64
/// bytes (the persistent hints give way to the positions before the step, Particles.h). With a
/// fire (theory.md §4.7) the flame and smoke caps count too, at 8 bytes more state and 16 more
/// output (Temperature, Flame).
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
/// The rules of "funnel.keyframes" alone (the GUI's profile editor checks each edit with them):
/// at least one keyframe, times finite and strictly increasing, each profile >= 2 pairs, z
/// strictly increasing, r in range, the spline through them staying above 0 (tf::Error
/// naming the keyframe and the pair).
void validateFunnelKeyframes(const FunnelSettings &funnel);

/// Writes a scene as a version-1 JSON document that parseScene reads back to an equal Scene.
std::string sceneToJson(const Scene &scene);

} // namespace tf
