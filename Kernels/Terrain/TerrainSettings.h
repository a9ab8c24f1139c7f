// TwisterForge engine: the settings of the terrain (the scene's "terrain" section).
//
// A section of the scene file (Scene/SceneKeys.h holds its keys' descriptors: key path,
// default, range, unit, help, ParaView property). Each member's default is its initializer;
// the JSON key it comes from is named beside it.
#pragma once

#include "Vec.h"

#include <string>

namespace tf {

enum class TerrainType { Plane, Heightfield };
/// Where a heightfield's samples come from: its "file", or the data handed over with the scene
/// (the ParaView source's Terrain input). Not a key of the scene file, which always names a file.
enum class TerrainSource { File, Input };
/// What a particle whose step crosses a heightfield terrain does (TerrainCollision.h).
enum class TerrainCollision { Remove, Slide };

/// "terrain": the ground (theory.md §5). Flat ground z = 0 by default.
struct TerrainSettings {
  TerrainType type = TerrainType::Plane;  ///< "type": "plane" | "heightfield"
  Vec3 point{0.0, 0.0, 0.0};              ///< "point" (plane): a point of the plane
  Vec3 normal{0.0, 0.0, 1.0};             ///< "normal" (plane): normalized on load, nonzero
  TerrainSource source = TerrainSource::File; ///< (heightfield) not a key: File, or Input (terrain.file not read)
  std::string file;                       ///< "file" (heightfield): path, relative to the scene file's folder
  std::string array = "elevation";        ///< "array" (heightfield): elevation array name
  double simplifyError = 0.0;             ///< "simplify_error" (heightfield): vertical error ε (m) of the simplified TIN, >= 0; 0 keeps every sample
  TerrainCollision collision = TerrainCollision::Remove; ///< "collision" (heightfield): "remove" | "slide"
};
} // namespace tf
