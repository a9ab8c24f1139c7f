// TwisterForge engine: the settings of the debris and the solids (the scene's "debris" and "solids" sections).
//
// A section of the scene file (Scene/SceneKeys.h holds its keys' descriptors: key path,
// default, range, unit, help, ParaView property). Each member's default is its initializer;
// the JSON key it comes from is named beside it.
#pragma once

#include "Vec.h"

#include <cstdint>
#include <string>

namespace tf {

/// "debris": pieces with inertia carried by the tornado (Kernels/Bodies/Debris.h). One-way coupled:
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

/// "solids": rigid pieces (planks, walls, roofs) held by breakable joints (Kernels/Bodies/Solids.h).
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
} // namespace tf
