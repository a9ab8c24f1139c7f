// TwisterForge engine: the table of scene keys (SceneKeys.h). One line per key: adding a key
// to the scene file means adding its member to the section's settings struct (with its
// default), one entry here, and the physics that uses it (Documentation/developing.md).
#include "Scene/SceneKeys.h"

#include <nlohmann/json.hpp>

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <type_traits>

namespace tf {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Ranges: [lo, hi] closed, (lo, hi] open below, ...
constexpr KeyRange closed(double lo, double hi) { return {lo, hi, false, false, false, false}; }
constexpr KeyRange integers(double lo, double hi) { return {lo, hi, false, false, false, true}; }
constexpr KeyRange positive() { return {0.0, kInf, true, true, false, false}; }
constexpr KeyRange openClosed(double lo, double hi) { return {lo, hi, true, false, false, false}; }
constexpr KeyRange finite() { return {-kInf, kInf, true, true, false, false}; }
constexpr KeyRange none() { return {}; }
const KeyRange kCoordinate = closed(-1e9, 1e9);

// Accessors of a member of tf::Scene, by type.
#define TF_NUMBER(m)                                                                           \
  [](const Scene &s) { KeyValue v; v.number = s.m; return v; },                                \
      [](Scene &s, const KeyValue &v) { s.m = v.number; }
#define TF_INTEGER(m)                                                                          \
  [](const Scene &s) { KeyValue v; v.integer = static_cast<std::int64_t>(s.m); return v; },    \
      [](Scene &s, const KeyValue &v) { s.m = static_cast<std::decay_t<decltype(s.m)>>(v.integer); }
#define TF_BOOLEAN(m)                                                                          \
  [](const Scene &s) { KeyValue v; v.integer = s.m ? 1 : 0; return v; },                       \
      [](Scene &s, const KeyValue &v) { s.m = v.integer != 0; }
#define TF_CHOICE(m) TF_INTEGER(m)
#define TF_STRING(m)                                                                           \
  [](const Scene &s) { KeyValue v; v.text = s.m; return v; },                                  \
      [](Scene &s, const KeyValue &v) { s.m = v.text; }
#define TF_VECTOR(m)                                                                           \
  [](const Scene &s) { KeyValue v; v.vector = s.m; return v; },                                \
      [](Scene &s, const KeyValue &v) { s.m = v.vector; }

using K = KeyType;
using A = KeyApplies;

// clang-format off
const std::vector<SceneKey> kKeys = {
  // path, type, property, unit, help, range, choices, applies, advanced, accessors[, slider]
  {"version", K::Integer, nullptr, "", "The scene-file format: 1.",
   integers(1, 1), {}, A::Always, false, TF_INTEGER(version)},
  {"name", K::String, "SceneName", "", "A title for the scene; ignored by the simulation.",
   none(), {}, A::Always, true, TF_STRING(name)},
  {"description", K::String, "SceneDescription", "", "What the scene shows; ignored by the simulation.",
   none(), {}, A::Always, true, TF_STRING(description)},

  {"time.dt", K::Number, "TimeStep", "s", "The simulation's step (the particles' emission and step grid, the debris, the solids); the core's own RK4 step is a whole multiple of it within its stability bound. The frame interval must be a whole multiple of it.",
   openClosed(0, 1), {}, A::Always, true, TF_NUMBER(time.dt), {0.0001, 0.01}},
  {"time.frame_interval", K::Number, "TimeFrameInterval", "s", "Time between output frames: frame k is at t = k × frame interval.",
   openClosed(0, 3600), {}, A::Always, true, TF_NUMBER(time.frameInterval), {0.001, 1}},
  {"time.frames", K::Integer, "TimeFrames", "", "Number of output frames.",
   integers(1, 1000000), {}, A::Always, false, TF_INTEGER(time.frames), {1, 1000}},

  {"core.points", K::Points, "CorePoints", "m", "Control points of the initial core, base first (at least 2, no two consecutive ones coincident).",
   finite(), {}, A::Always, false, nullptr, nullptr},
  {"core.interpolation", K::Choice, "CoreInterpolation", "", "How the control points become a curve: a spline through them or the polyline.",
   none(), {"spline", "polyline"}, A::Always, true, TF_CHOICE(core.interpolation)},
  {"core.closed", K::Boolean, "CoreClosed", "", "A closed filament (a vortex ring) instead of a core from the ground to the cloud.",
   none(), {}, A::Always, true, TF_BOOLEAN(core.closed)},
  {"core.segments", K::Integer, "CoreSegments", "", "Segments of the core after arc-length resampling (at least 3 for a closed core).",
   integers(2, 100000), {}, A::Always, true, TF_INTEGER(core.segments), {2, 400}},
  {"core.circulation", K::Number, "CoreCirculation", "m²/s", "Circulation Γ of the core; its sign is the sense of rotation (right-hand rule about the base-to-top tangent).",
   {-1e8, 1e8, false, false, true, false}, {}, A::Always, false, TF_NUMBER(core.circulation), {-100000, 100000}},
  {"core.core_radius_fraction", K::Number, "CoreRadiusFraction", "", "The filament's core radius a as a fraction of its initial length.",
   openClosed(0, 0.05), {}, A::Always, true, TF_NUMBER(core.coreRadiusFraction), {0.0001, 0.05}},
  {"core.self_advection", K::Boolean, "CoreSelfAdvection", "", "The core moves by the velocity it induces on itself; off: a static core that only drifts with the wind.",
   none(), {}, A::Always, true, TF_BOOLEAN(core.selfAdvection)},
  {"core.wind", K::Vector3, "CoreWind", "m/s", "The ambient wind that carries the whole tornado (core, air, debris, solids): [x, y, z], or a list of keyframes {time, wind} blended in time like the profiles (the Core Wind Keyframes table).",
   closed(-1000, 1000), {}, A::Always, true, TF_VECTOR(core.wind)},
  {"core.base", K::Choice, "CoreBase", "", "Where the core's base is: on the ground (put onto the ground or terrain below it and kept there) or aloft (a funnel cloud that has not touched down).",
   none(), {"ground", "aloft"}, A::Always, true, TF_CHOICE(core.base)},
  {"core.top", K::Choice, "CoreTop", "", "The top end: tethered to the parent storm (moves with the wind) or free (moves by self-induction).",
   none(), {"tethered", "free"}, A::Always, true, TF_CHOICE(core.top)},
  {"core.smoothing", K::Number, "CoreSmoothing", "1/s", "Damping rate of the core's shortest (two-segment) waves, a fourth-derivative hyperviscosity: a wave n segments long is damped at this rate times sin^4(pi/n); 0 = off.",
   closed(0, 1000), {}, A::Always, true, TF_NUMBER(core.smoothing), {0, 50}},
  {"core.suction_vortices", K::Integer, "CoreSuctionVortices", "", "Suction vortices: secondary vortex filaments orbiting inside the core of maximum wind, each inducing and induced by the main core (0 = none).",
   integers(0, 6), {}, A::Always, true, TF_INTEGER(core.suctionVortices), {0, 6}},
  {"core.suction_circulation_fraction", K::Number, "CoreSuctionCirculationFraction", "", "The circulation of each suction vortex as a fraction of the core's, Γ_s / Γ (same sense of rotation).",
   openClosed(0, 1), {}, A::Always, true, TF_NUMBER(core.suctionCirculationFraction), {0.02, 0.5}},
  {"core.suction_radius", K::Number, "CoreSuctionRadius", "", "The suction vortices' starting distance from the core as a fraction of the radius of maximum wind r_c(z) = κ f(z).",
   openClosed(0, 1), {}, A::Always, true, TF_NUMBER(core.suctionRadius), {0.2, 1}},
  {"core.suction_core_radius", K::Number, "CoreSuctionCoreRadius", "m", "The radius at which a suction vortex's own wind peaks (its Biot–Savart regularization in the air).",
   openClosed(0, 1e4), {}, A::Always, true, TF_NUMBER(core.suctionCoreRadius), {0.5, 50}},

  {"funnel.alpha", K::Number, "FunnelAlpha", "m²/s", "Strength α of the stream function Ψ = α (r − f(z)): the flow along the core, > 0 an updraft, < 0 a downdraft (a vortex sink).",
   {-1e7, 1e7, false, false, true, false}, {}, A::Always, true, TF_NUMBER(funnel.alpha), {-5000, 5000}},
  {"funnel.swirl", K::Choice, "FunnelSwirl", "", "The swirl speed: the core's Biot–Savart velocity scaled by the core law (bent cores) or the core law itself (cheaper).",
   none(), {"biot_savart", "local"}, A::Always, true, TF_CHOICE(funnel.swirl)},
  {"funnel.core_model", K::Choice, "FunnelCoreModel", "", "The vortex-core law of the swirl: the paper's filament (unbounded at the axis, for comparison with the paper: stiff there, so the particles near the axis are traced less accurately, p95 0.3 m after 1 s at the default particle steps), or a core of maximum wind at r_c = κ f(z): Rankine, Burgers–Rott, Vatistas (n = 2).",
   none(), {"filament", "rankine", "burgers_rott", "vatistas"}, A::Always, true, TF_CHOICE(funnel.coreModel)},
  {"funnel.max_wind_radius", K::Number, "FunnelMaxWindRadius", "", "κ: the radius of maximum wind r_c(z) = κ f(z), a fraction of the profile radius (plausible 0.5 to 2; unused by the filament law).",
   openClosed(0, 10), {}, A::Always, true, TF_NUMBER(funnel.maxWindRadius), {0.1, 3}},
  {"funnel.keyframes", K::Keyframes, "FunnelKeyframes", "m", "Profile keyframes r = f(z) as (time, z, r) rows: rows of one time form one profile (z increasing, r > 0).",
   positive(), {}, A::Always, false, nullptr, nullptr},
  {"funnel.turbulence_amplitude", K::Number, "FunnelTurbulenceAmplitude", "m/s", "Divergence-free curl-noise turbulence added to the air's velocity: A, the RMS of its speed a length scale or more above the ground (weaker below, no flow through the ground); 0 = off.",
   closed(0, 100), {}, A::Always, true, TF_NUMBER(funnel.turbulenceAmplitude), {0, 20}},
  {"funnel.turbulence_length", K::Number, "FunnelTurbulenceLength", "m", "L: the turbulence's length scale, the noise's lattice spacing (the eddies' size) and the height of its ramp above the ground.",
   openClosed(0, 10000), {}, A::Always, true, TF_NUMBER(funnel.turbulenceLength), {0.5, 200}},
  {"funnel.turbulence_time", K::Number, "FunnelTurbulenceTime", "s", "T: the turbulence's time scale, the time its pattern takes to change (the noise's fourth coordinate is t/T).",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(funnel.turbulenceTime), {0.1, 60}},
  {"funnel.turbulence_seed", K::Integer, "FunnelTurbulenceSeed", "", "Seed of the turbulence's noise field.",
   integers(0, 9007199254740992.0), {}, A::Always, true, TF_INTEGER(funnel.turbulenceSeed), {0, 1000}},

  {"particles.per_step", K::Integer, "ParticlesPerStep", "", "Dust particles seeded per core step, where particles.emit says (0: no dust).",
   integers(0, 10000000), {}, A::Always, false, TF_INTEGER(particles.perStep), {0, 100}},
  {"particles.max", K::Integer, "ParticlesMax", "", "The dust particles' cap: when it is reached their oldest go first.",
   integers(0, 100000000), {}, A::Always, true, TF_INTEGER(particles.max), {0, 1000000}},
  {"particles.lifetime", K::Number, "ParticlesLifetime", "s", "A dust particle is removed when its age passes this.",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(particles.lifetime), {0.5, 30}},
  {"particles.condensation_per_step", K::Integer, "ParticlesCondensationPerStep", "", "Condensation particles seeded per core step throughout the funnel r < f(z) along the core, the visible funnel (0: none).",
   integers(0, 10000000), {}, A::Always, true, TF_INTEGER(particles.condensationPerStep), {0, 50}},
  {"particles.condensation_max", K::Integer, "ParticlesCondensationMax", "", "The condensation particles' cap: when it is reached their oldest go first.",
   integers(0, 100000000), {}, A::Always, true, TF_INTEGER(particles.condensationMax), {0, 1000000}},
  {"particles.condensation_lifetime", K::Number, "ParticlesCondensationLifetime", "s", "A condensation particle is removed when its age passes this.",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(particles.condensationLifetime), {0.5, 60}},
  {"particles.flame_per_step", K::Integer, "ParticlesFlamePerStep", "", "Flame particles seeded per core step in the burning disk at the base (particles.fire_radius), with a temperature and a flame from the noise (0: no fire).",
   integers(0, 10000000), {}, A::Always, true, TF_INTEGER(particles.flamePerStep), {0, 50}},
  {"particles.flame_max", K::Integer, "ParticlesFlameMax", "", "The flame particles' cap: when it is reached their oldest go first.",
   integers(0, 100000000), {}, A::Always, true, TF_INTEGER(particles.flameMax), {0, 1000000}},
  {"particles.flame_lifetime", K::Number, "ParticlesFlameLifetime", "s", "A flame particle is removed when its age passes this.",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(particles.flameLifetime), {0.1, 10}},
  {"particles.smoke_per_step", K::Integer, "ParticlesSmokePerStep", "", "Smoke particles seeded per core step where the fire burns hardest (the strongest flame of four points of the burning disk), hot, rising by their buoyancy (0: no smoke).",
   integers(0, 10000000), {}, A::Always, true, TF_INTEGER(particles.smokePerStep), {0, 50}},
  {"particles.smoke_max", K::Integer, "ParticlesSmokeMax", "", "The smoke particles' cap: when it is reached their oldest go first.",
   integers(0, 100000000), {}, A::Always, true, TF_INTEGER(particles.smokeMax), {0, 1000000}},
  {"particles.smoke_lifetime", K::Number, "ParticlesSmokeLifetime", "s", "A smoke particle is removed when its age passes this.",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(particles.smokeLifetime), {0.5, 60}},
  {"particles.fire_radius", K::Number, "ParticlesFireRadius", "m", "Radius of the burning disk on the ground around the core's base, where flame and smoke particles are seeded.",
   openClosed(0, 1e5), {}, A::Always, true, TF_NUMBER(particles.fireRadius), {0.5, 100}},
  {"particles.fire_temperature", K::Number, "ParticlesFireTemperature", "K", "The hottest a flame or smoke particle starts above the ambient temperature: T0 - Ta = this x clamp(1/2 + noise, 0, 1).",
   openClosed(0, 5000), {}, A::Always, true, TF_NUMBER(particles.fireTemperature), {50, 1500}},
  {"particles.ambient_temperature", K::Number, "ParticlesAmbientTemperature", "K", "The air's temperature Ta, to which particles cool.",
   openClosed(0, 1000), {}, A::Always, true, TF_NUMBER(particles.ambientTemperature), {200, 330}},
  {"particles.cooling_time", K::Number, "ParticlesCoolingTime", "s", "Newtonian cooling: a particle's excess temperature T - Ta decays as exp(-t / this).",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(particles.coolingTime), {0.1, 30}},
  {"particles.flame_time", K::Number, "ParticlesFlameTime", "s", "A flame particle's flame intensity decays as exp(-t / this).",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(particles.flameTime), {0.05, 10}},
  {"particles.buoyancy", K::Number, "ParticlesBuoyancy", "(m/s)/K", "Buoyant rise speed per kelvin of excess temperature: a hot particle rises at this x (T - Ta) on top of the flow (0: none).",
   closed(0, 10), {}, A::Always, true, TF_NUMBER(particles.buoyancy), {0, 0.1}},
  {"particles.fire_noise_scale", K::Number, "ParticlesFireNoiseScale", "m", "Length scale of the noise that gives flame and smoke particles their initial temperature and flame.",
   openClosed(0, 1e5), {}, A::Always, true, TF_NUMBER(particles.fireNoiseScale), {0.1, 50}},
  {"particles.fire_noise_time", K::Number, "ParticlesFireNoiseTime", "s", "Time scale of that noise: how fast the fire's hot spots change.",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(particles.fireNoiseTime), {0.05, 20}},
  {"particles.density_resolution", K::Integer, "ParticlesDensityResolution", "", "Grid points along each axis of the Density output (the particles per m³ of each kind over the particles' domain); 0: no Density.",
   integers(0, 512), {}, A::Always, true, TF_INTEGER(particles.densityResolution), {0, 256}},
  {"particles.seed", K::Integer, "ParticlesSeed", "", "Seed of the particles' counter-based random numbers.",
   integers(0, 9007199254740992.0), {}, A::Always, true, TF_INTEGER(particles.seed), {0, 1000}},
  {"particles.emit", K::Choice, "ParticlesEmit", "", "Where dust particles are seeded: in a disk at the base, or in the tube around the core.",
   none(), {"base", "core"}, A::Always, true, TF_CHOICE(particles.emit)},
  {"particles.emit_radius_factor", K::Number, "ParticlesEmitRadiusFactor", "", "Seeding radius k: particles start at r < k f(z).",
   openClosed(0, 100), {}, A::Always, true, TF_NUMBER(particles.emitRadiusFactor), {0.1, 5}},
  {"particles.device", K::Choice, "ParticlesDevice", "", "Where the particle kernels run: a GPU when there is one (auto), the CPU, or the GPU.",
   none(), {"auto", "cpu", "gpu"}, A::Always, true, TF_CHOICE(particles.device)},
  {"particles.step_interval", K::Number, "ParticlesStepInterval", "s", "The particles' step: a whole number of core steps (rounded, at least one), cut at frames; within it each particle takes the substeps it needs.",
   openClosed(0, 10), {}, A::Always, true, TF_NUMBER(particles.stepInterval), {0.001, 0.04}},
  {"particles.max_turn", K::Number, "ParticlesMaxTurn", "rad", "The particles' accuracy: each particle takes enough substeps (RK2 in the frame that turns with the swirl) that it turns by at most this about the core's axis in one.",
   openClosed(0, 3.14159), {}, A::Always, true, TF_NUMBER(particles.maxTurn), {0.005, 0.5}},

  {"terrain.type", K::Choice, "TerrainType", "", "The ground: a plane, a height field (a file or the Terrain input) triangulated with CGAL, or a sea of travelling waves that moves with time.",
   none(), {"plane", "heightfield", "sea"}, A::Always, true, TF_CHOICE(terrain.type)},
  {"terrain.point", K::Vector3, "TerrainPoint", "m", "A point of the plane.",
   finite(), {}, A::PlaneTerrain, true, TF_VECTOR(terrain.point)},
  {"terrain.normal", K::Vector3, "TerrainNormal", "", "The plane's normal, pointing into the air (normalized on load; nonzero).",
   finite(), {}, A::PlaneTerrain, true, TF_VECTOR(terrain.normal)},
  {"terrain.file", K::String, "TerrainFile", "", "The height field: a .vti image, a .vtp point set, a .csv of x, y, z, or a .vti.series time series of .vti images (a height field that moves; relative to the scene file's folder).",
   none(), {}, A::HeightfieldTerrain, true, TF_STRING(terrain.file)},
  {"terrain.array", K::String, "TerrainArray", "", "The elevation array of the height field's image (the file's or the Terrain input's).",
   none(), {}, A::HeightfieldTerrain, true, TF_STRING(terrain.array)},
  {"terrain.simplify_error", K::Number, "TerrainSimplifyError", "m", "Vertical error allowed when simplifying the triangulated height field (0 keeps every sample).",
   closed(0, 1e4), {}, A::HeightfieldTerrain, true, TF_NUMBER(terrain.simplifyError), {0, 10}},
  {"terrain.collision", K::Choice, "TerrainCollision", "", "A particle whose step crosses the height field is removed, or slides along it.",
   none(), {"remove", "slide"}, A::HeightfieldTerrain, true, TF_CHOICE(terrain.collision)},
  {"terrain.wave1_amplitude", K::Number, "TerrainWave1Amplitude", "m", "The sea's first wave: its amplitude a (half the crest-to-trough height; 0 switches it off; at most λ/14, the steepest wave before it breaks).",
   closed(0, 100), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[0].amplitude), {0, 3}},
  {"terrain.wave1_wavelength", K::Number, "TerrainWave1Wavelength", "m", "The sea's first wave: its wavelength λ, crest to crest.",
   closed(0.5, 1e4), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[0].wavelength), {5, 200}},
  {"terrain.wave1_direction", K::Number, "TerrainWave1Direction", "°", "The sea's first wave: the direction it travels to, counter-clockwise from +x.",
   closed(-360, 360), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[0].direction), {-180, 180}},
  {"terrain.wave1_speed", K::Number, "TerrainWave1Speed", "m/s", "The sea's first wave: its phase speed (0: deep water, sqrt(g λ / 2π)).",
   closed(0, 1000), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[0].speed), {0, 30}},
  {"terrain.wave1_phase", K::Number, "TerrainWave1Phase", "°", "The sea's first wave: its phase φ at x = y = t = 0.",
   closed(-360, 360), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[0].phase), {-180, 180}},
  {"terrain.wave2_amplitude", K::Number, "TerrainWave2Amplitude", "m", "The sea's second wave: its amplitude a (half the crest-to-trough height; 0 switches it off; at most λ/14, the steepest wave before it breaks).",
   closed(0, 100), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[1].amplitude), {0, 3}},
  {"terrain.wave2_wavelength", K::Number, "TerrainWave2Wavelength", "m", "The sea's second wave: its wavelength λ, crest to crest.",
   closed(0.5, 1e4), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[1].wavelength), {5, 200}},
  {"terrain.wave2_direction", K::Number, "TerrainWave2Direction", "°", "The sea's second wave: the direction it travels to, counter-clockwise from +x.",
   closed(-360, 360), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[1].direction), {-180, 180}},
  {"terrain.wave2_speed", K::Number, "TerrainWave2Speed", "m/s", "The sea's second wave: its phase speed (0: deep water, sqrt(g λ / 2π)).",
   closed(0, 1000), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[1].speed), {0, 30}},
  {"terrain.wave2_phase", K::Number, "TerrainWave2Phase", "°", "The sea's second wave: its phase φ at x = y = t = 0.",
   closed(-360, 360), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[1].phase), {-180, 180}},
  {"terrain.wave3_amplitude", K::Number, "TerrainWave3Amplitude", "m", "The sea's third wave: its amplitude a (half the crest-to-trough height; 0 switches it off; at most λ/14, the steepest wave before it breaks).",
   closed(0, 100), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[2].amplitude), {0, 3}},
  {"terrain.wave3_wavelength", K::Number, "TerrainWave3Wavelength", "m", "The sea's third wave: its wavelength λ, crest to crest.",
   closed(0.5, 1e4), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[2].wavelength), {5, 200}},
  {"terrain.wave3_direction", K::Number, "TerrainWave3Direction", "°", "The sea's third wave: the direction it travels to, counter-clockwise from +x.",
   closed(-360, 360), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[2].direction), {-180, 180}},
  {"terrain.wave3_speed", K::Number, "TerrainWave3Speed", "m/s", "The sea's third wave: its phase speed (0: deep water, sqrt(g λ / 2π)).",
   closed(0, 1000), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[2].speed), {0, 30}},
  {"terrain.wave3_phase", K::Number, "TerrainWave3Phase", "°", "The sea's third wave: its phase φ at x = y = t = 0.",
   closed(-360, 360), {}, A::SeaTerrain, true, TF_NUMBER(terrain.waves[2].phase), {-180, 180}},

  {"debris.count", K::Integer, "DebrisCount", "", "Pieces lying on the ground at t = 0 (0: no debris).",
   integers(0, 10000000), {}, A::Always, true, TF_INTEGER(debris.count), {0, 10000}},
  {"debris.mass", K::Number, "DebrisMass", "kg", "Mass of a piece.",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(debris.mass), {0.01, 10}},
  {"debris.size", K::Number, "DebrisSize", "m", "Diameter of a piece (frontal area π size²/4).",
   openClosed(0, 100), {}, A::Always, true, TF_NUMBER(debris.size), {0.01, 2}},
  {"debris.drag_coefficient", K::Number, "DebrisDragCoefficient", "", "C_d of the quadratic drag law.",
   closed(0, 100), {}, A::Always, true, TF_NUMBER(debris.dragCoefficient), {0, 2}},
  {"debris.air_density", K::Number, "DebrisAirDensity", "kg/m³", "Density of the air in the drag law.",
   openClosed(0, 100), {}, A::Always, true, TF_NUMBER(debris.airDensity), {0.5, 2}},
  {"debris.gravity", K::Number, "DebrisGravity", "m/s²", "Gravity g, pointing down (−z).",
   closed(0, 1000), {}, A::Always, true, TF_NUMBER(debris.gravity), {0, 20}},
  {"debris.liftoff_speed", K::Number, "DebrisLiftoffSpeed", "m/s", "Wind speed above which a resting piece lifts off.",
   closed(0, 1e4), {}, A::Always, true, TF_NUMBER(debris.liftoffSpeed), {0, 100}},
  {"debris.restitution", K::Number, "DebrisRestitution", "", "Ratio of the normal rebound speed to the impact speed.",
   closed(0, 1), {}, A::Always, true, TF_NUMBER(debris.restitution)},
  {"debris.friction", K::Number, "DebrisFriction", "", "Coulomb friction coefficient on the ground.",
   closed(0, 100), {}, A::Always, true, TF_NUMBER(debris.friction), {0, 1}},
  {"debris.emit_center", K::Vector3, "DebrisEmitCenter", "m", "Centre of the emission disk on the ground; not given: under the core's base.",
   kCoordinate, {}, A::Present, true,
   [](const Scene &s) { KeyValue v; v.vector = s.debris.emitCenter; v.present = !s.debris.emitAtCore; return v; },
   [](Scene &s, const KeyValue &v) { s.debris.emitCenter = v.vector; s.debris.emitAtCore = !v.present; }},
  {"debris.emit_radius", K::Number, "DebrisEmitRadius", "m", "Radius of the emission disk on the ground.",
   openClosed(0, 1e6), {}, A::Always, true, TF_NUMBER(debris.emitRadius), {1, 1000}},
  {"debris.seed", K::Integer, "DebrisSeed", "", "Seed of the emission's random numbers.",
   integers(0, 9007199254740992.0), {}, A::Always, true, TF_INTEGER(debris.seed), {0, 1000}},

  {"solids.source", K::Choice, "SolidsSource", "", "Rigid pieces: none, a house of planks, or the pieces of a .vtp file.",
   none(), {"none", "house", "file"}, A::Always, true, TF_CHOICE(solids.source)},
  {"solids.file", K::String, "SolidsFile", "", "A .vtp of separate pieces (cell array PieceId, or connected components), relative to the scene file's folder.",
   none(), {}, A::SolidsFile, true, TF_STRING(solids.file)},
  {"solids.position", K::Vector3, "SolidsPosition", "m", "Centre of the house's floor (its foot on the ground).",
   kCoordinate, {}, A::Always, true, TF_VECTOR(solids.position)},
  {"solids.house_size", K::Vector3, "SolidsHouseSize", "m", "Width (x), depth (y) and wall height (z) of the house.",
   openClosed(0, 1000), {}, A::Always, true, TF_VECTOR(solids.houseSize)},
  {"solids.plank_thickness", K::Number, "SolidsPlankThickness", "m", "Thickness of the house's planks (below half its width and depth).",
   openClosed(0, 100), {}, A::Always, true, TF_NUMBER(solids.plankThickness), {0.01, 0.5}},
  {"solids.plank_height", K::Number, "SolidsPlankHeight", "m", "Height of a wall plank (at most the wall height).",
   openClosed(0, 100), {}, A::Always, true, TF_NUMBER(solids.plankHeight), {0.05, 1}},
  {"solids.density", K::Number, "SolidsDensity", "kg/m³", "Density of the pieces (wood: 400–700).",
   openClosed(0, 1e5), {}, A::Always, true, TF_NUMBER(solids.density), {100, 2000}},
  {"solids.drag_coefficient", K::Number, "SolidsDragCoefficient", "", "C of the per-face pressure law.",
   closed(0, 100), {}, A::Always, true, TF_NUMBER(solids.dragCoefficient), {0, 3}},
  {"solids.air_density", K::Number, "SolidsAirDensity", "kg/m³", "Density of the air in the pressure law.",
   openClosed(0, 100), {}, A::Always, true, TF_NUMBER(solids.airDensity), {0.5, 2}},
  {"solids.gravity", K::Number, "SolidsGravity", "m/s²", "Gravity g, pointing down (−z).",
   closed(0, 1000), {}, A::Always, true, TF_NUMBER(solids.gravity), {0, 20}},
  {"solids.joint_breaking_force", K::Number, "SolidsJointBreakingForce", "N", "A joint between two pieces breaks above this load.",
   openClosed(0, 1e12), {}, A::Always, true, TF_NUMBER(solids.jointBreakingForce), {1000, 200000}},
  {"solids.anchor_to_ground", K::Boolean, "SolidsAnchorToGround", "", "Pieces touching the ground are jointed to it.",
   none(), {}, A::Always, true, TF_BOOLEAN(solids.anchorToGround)},
  {"solids.friction", K::Number, "SolidsFriction", "", "Bullet's friction coefficient of the pieces.",
   closed(0, 100), {}, A::Always, true, TF_NUMBER(solids.friction), {0, 1}},
  {"solids.restitution", K::Number, "SolidsRestitution", "", "Bullet's restitution of the pieces.",
   closed(0, 1), {}, A::Always, true, TF_NUMBER(solids.restitution)},
};
// clang-format on

} // namespace

std::string KeyRange::text() const {
  const auto bound = [this](double b) {
    return integer && std::isfinite(b) ? std::to_string(static_cast<long long>(b))
                                       : formatNumber(b);
  };
  return std::string(loOpen ? "(" : "[") + bound(lo) + ", " + bound(hi) +
         (hiOpen ? ")" : "]") + (nonzero ? ", not 0" : "");
}

std::string SceneKey::section() const {
  const std::string p(path);
  const std::size_t dot = p.find('.');
  return dot == std::string::npos ? std::string() : p.substr(0, dot);
}

std::string SceneKey::label() const {
  std::string words;
  for (const char *c = property ? property : path; *c; ++c) {
    if (std::isupper(static_cast<unsigned char>(*c)) && !words.empty())
      words += ' ';
    words += *c;
  }
  return words;
}

std::string SceneKey::name() const {
  const std::string p(path);
  const std::size_t dot = p.find('.');
  return dot == std::string::npos ? p : p.substr(dot + 1);
}

KeyValue SceneKey::defaultValue() const {
  static const Scene defaults = defaultScene();
  return get ? get(defaults) : KeyValue{};
}

bool SceneKey::isPath() const {
  const std::string p(path);
  return type == KeyType::String && (p == "terrain.file" || p == "solids.file");
}

bool SceneKey::appliesTo(const Scene &scene) const {
  switch (applies) {
  case KeyApplies::Always: return true;
  case KeyApplies::PlaneTerrain: return scene.terrain.type == TerrainType::Plane;
  case KeyApplies::HeightfieldTerrain: return scene.terrain.type == TerrainType::Heightfield;
  case KeyApplies::SeaTerrain: return scene.terrain.type == TerrainType::Sea;
  case KeyApplies::SolidsFile: return scene.solids.source == SolidsSource::File;
  case KeyApplies::Present: return get && get(scene).present;
  }
  return true;
}

KeyShownWhen SceneKey::shownWhen() const {
  switch (applies) {
  case KeyApplies::PlaneTerrain: return {"terrain.type", {std::int64_t(TerrainType::Plane)}, false};
  case KeyApplies::HeightfieldTerrain:
    return {"terrain.type", {std::int64_t(TerrainType::Heightfield)}, false};
  case KeyApplies::SeaTerrain: return {"terrain.type", {std::int64_t(TerrainType::Sea)}, false};
  case KeyApplies::SolidsFile: return {"solids.source", {std::int64_t(SolidsSource::File)}, false};
  case KeyApplies::Always:
  case KeyApplies::Present: break;
  }
  // Read and written whatever their gate, but of no use without debris or solids: the panel
  // hides them (a piece of the Debris Seeds or Solids input uses them all the same).
  const std::string p(path), s = section();
  if (s == "debris" && p != "debris.count")
    return {"debris.count", {0}, true};
  if (s == "solids" && p != "solids.source") {
    static const char *const house[] = {"solids.position", "solids.house_size",
                                        "solids.plank_thickness", "solids.plank_height"};
    for (const char *h : house)
      if (p == h)
        return {"solids.source", {std::int64_t(SolidsSource::House)}, false};
    return {"solids.source", {std::int64_t(SolidsSource::None)}, true};
  }
  return {};
}

std::string SceneKey::format(const KeyValue &v) const {
  switch (type) {
  case KeyType::Number: return formatNumber(v.number);
  case KeyType::Integer: return std::to_string(v.integer);
  case KeyType::Boolean: return v.integer ? "true" : "false";
  case KeyType::String: return "\"" + v.text + "\"";
  case KeyType::Choice:
    return v.integer >= 0 && v.integer < std::int64_t(choices.size())
               ? "\"" + std::string(choices[std::size_t(v.integer)]) + "\""
               : std::to_string(v.integer);
  case KeyType::Vector3:
    return "(" + formatNumber(v.vector.x) + ", " + formatNumber(v.vector.y) + ", " +
           formatNumber(v.vector.z) + ")";
  case KeyType::Points:
  case KeyType::Keyframes: return "";
  }
  return "";
}

const std::vector<SceneKey> &sceneKeys() { return kKeys; }

const SceneKey *findSceneKey(const std::string &path) {
  for (const SceneKey &k : kKeys)
    if (path == k.path)
      return &k;
  return nullptr;
}

const SceneKey *sceneKeyOfError(const std::string &errorKey) {
  // The longest key that is the error key or a prefix of it followed by '[' or '.'.
  const SceneKey *best = nullptr;
  std::size_t bestLength = 0;
  for (const SceneKey &k : kKeys) {
    const std::size_t n = std::char_traits<char>::length(k.path);
    if (errorKey.compare(0, n, k.path) != 0)
      continue;
    if (errorKey.size() > n && errorKey[n] != '[' && errorKey[n] != '.')
      continue;
    if (n > bestLength) {
      best = &k;
      bestLength = n;
    }
  }
  return best;
}

const std::vector<std::string> &sceneSections() {
  static const std::vector<std::string> sections = {"time",    "core",    "funnel", "particles",
                                                    "terrain", "debris",  "solids"};
  return sections;
}

std::string sceneKeysJson() {
  using Json = nlohmann::ordered_json;
  Json keys = Json::array();
  const char *typeNames[] = {"number", "integer", "boolean", "string",
                             "choice", "vector3", "points",  "keyframes"};
  const char *appliesNames[] = {"always", "plane_terrain", "heightfield_terrain", "solids_file",
                                "present", "sea_terrain"};
  const Scene defaults = defaultScene();
  for (const SceneKey &k : kKeys) {
    Json j;
    j["key"] = k.path;
    j["type"] = typeNames[static_cast<int>(k.type)];
    j["property"] = k.property ? Json(k.property) : Json(nullptr);
    j["label"] = k.label();
    j["unit"] = k.unit;
    j["help"] = k.help;
    j["applies"] = appliesNames[static_cast<int>(k.applies)];
    j["advanced"] = k.advanced;
    if (k.type == KeyType::Number || k.type == KeyType::Integer || k.type == KeyType::Vector3 ||
        k.type == KeyType::Points || k.type == KeyType::Keyframes) {
      const auto bound = [](double b) { return std::isfinite(b) ? Json(b) : Json(nullptr); };
      j["range"] = {{"lo", bound(k.range.lo)},        {"hi", bound(k.range.hi)},
                    {"lo_open", k.range.loOpen},     {"hi_open", k.range.hiOpen},
                    {"nonzero", k.range.nonzero},    {"text", k.range.text()}};
    }
    if (!k.choices.empty())
      j["choices"] = k.choices;
    if (k.slider.given())
      j["slider"] = {{"lo", k.slider.lo}, {"hi", k.slider.hi}};
    const KeyShownWhen shown = k.shownWhen();
    if (shown.key)
      j["shown_when"] = {{"key", shown.key}, {"values", shown.values}, {"unless", shown.unless}};
    const KeyValue v = k.defaultValue();
    switch (k.type) {
    case KeyType::Number: j["default"] = v.number; break;
    case KeyType::Integer:
    case KeyType::Boolean:
    case KeyType::Choice: j["default"] = v.integer; break;
    case KeyType::String: j["default"] = v.text; break;
    case KeyType::Vector3: j["default"] = {v.vector.x, v.vector.y, v.vector.z}; break;
    case KeyType::Points: {
      Json points = Json::array();
      for (const Vec3 &p : defaults.core.points)
        points.push_back({p.x, p.y, p.z});
      j["default"] = points;
      break;
    }
    case KeyType::Keyframes: {
      Json rows = Json::array(); // (time, z, r) rows, as the property holds them
      for (const ProfileKeyframe &f : defaults.funnel.keyframes)
        for (const Vec2 &zr : f.profile)
          rows.push_back({f.time, zr.x, zr.y});
      j["default"] = rows;
      break;
    }
    }
    if (k.applies == KeyApplies::Present)
      j["default_present"] = v.present;
    j["default_text"] = k.format(v);
    keys.push_back(j);
  }
  return Json({{"sections", sceneSections()}, {"keys", keys}}).dump(1) + "\n";
}

} // namespace tf
