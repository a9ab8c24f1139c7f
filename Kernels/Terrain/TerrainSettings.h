// TwisterForge engine: the settings of the terrain (the scene's "terrain" section).
//
// A section of the scene file (Scene/SceneKeys.h holds its keys' descriptors: key path,
// default, range, unit, help, ParaView property). Each member's default is its initializer;
// the JSON key it comes from is named beside it.
#pragma once

#include "Vec.h"

#include <array>
#include <string>

namespace tf {

enum class TerrainType { Plane, Heightfield, Sea };
/// Where a heightfield's samples come from: its "file", or the data handed over with the scene
/// (the ParaView source's Terrain input). Not a key of the scene file, which always names a file.
enum class TerrainSource { File, Input };
/// What a particle whose step crosses a heightfield terrain does (TerrainCollision.h).
enum class TerrainCollision { Remove, Slide };

/// The sea's waves: a fixed number of keys terrain.wave1_* ... terrain.wave3_* (Sea.h).
constexpr int kSeaWaves = 3;

/// One travelling wave of the "sea" terrain, a cos(k·(x, y) − ω t + φ) (theory.md §5.10).
struct SeaWave {
  double amplitude = 0.0;  ///< "waveN_amplitude": a (m), >= 0; 0 switches the wave off
  double wavelength = 40.0; ///< "waveN_wavelength": λ = 2π/|k| (m), > 0
  double direction = 0.0;  ///< "waveN_direction": where it travels to, degrees counter-clockwise from +x
  double speed = 0.0;      ///< "waveN_speed": phase speed c = ω/|k| (m/s), >= 0; 0: deep water, sqrt(g λ / 2π)
  double phase = 0.0;      ///< "waveN_phase": φ (degrees)
};

/// "terrain": the ground (theory.md §5). Flat ground z = 0 by default.
struct TerrainSettings {
  TerrainType type = TerrainType::Plane;  ///< "type": "plane" | "heightfield" | "sea"
  Vec3 point{0.0, 0.0, 0.0};              ///< "point" (plane): a point of the plane
  Vec3 normal{0.0, 0.0, 1.0};             ///< "normal" (plane): normalized on load, nonzero
  TerrainSource source = TerrainSource::File; ///< (heightfield) not a key: File, or Input (terrain.file not read)
  std::string file;                       ///< "file" (heightfield): path, relative to the scene file's folder
  std::string array = "elevation";        ///< "array" (heightfield): elevation array name
  double simplifyError = 0.0;             ///< "simplify_error" (heightfield): vertical error ε (m) of the simplified TIN, >= 0; 0 keeps every sample
  TerrainCollision collision = TerrainCollision::Remove; ///< "collision" (heightfield): "remove" | "slide"
  /// "wave1_*" ... "wave3_*" (sea): a swell and two shorter wind waves by default.
  std::array<SeaWave, kSeaWaves> waves{{{0.6, 60.0, 0.0, 0.0, 0.0},
                                        {0.3, 25.0, 35.0, 0.0, 90.0},
                                        {0.0, 12.0, -40.0, 0.0, 0.0}}};
};
} // namespace tf
