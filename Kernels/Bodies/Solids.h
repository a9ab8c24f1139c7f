// TwisterForge engine: rigid solids torn apart by the tornado (theory.md §9.2), on Bullet.
//
// One-way coupling: the tornado's flow pushes the pieces, the pieces do not change the flow.
// Bullet (the Debian package libbullet-dev, its double-precision build) is the rigid-body
// solver: a btDiscreteDynamicsWorld, single threaded, with the sequential-impulse solver in
// its fixed order, stepped once per simulation substep with a fixed step, so a run is bit for
// bit the same run to run.
//
// Pieces. Each piece is a closed, outward-oriented triangle surface (a plank, a wall, a
// vehicle box). Its mass properties come from the surface by the divergence theorem (a sum
// of signed tetrahedra): volume V, centroid c, inertia tensor I about c, all exact for the
// polyhedron; mass m = density × V. The rigid body's frame sits at c along I's principal axes
// (Jacobi diagonalization). The collision shape is the convex hull of the piece's vertices
// (exact for planks and boxes, the hull for a non-convex piece), with a collision margin of
// min(1 cm, a tenth of the piece's thinnest extent).
//
// Drag (the model). The force of the air is integrated over each piece's surface triangles:
// for triangle j with centroid c_j, outward unit normal n_j and area A_j, the relative wind
// there is w_j = u(c_j) − (v + ω × (c_j − x)) (u the tornado's velocity, v, ω, x the piece's
// velocity, angular velocity and centre of mass), and a windward face (w_j·n_j < 0) takes the
// pressure force
//
//     F_j = ½ ρ C |w_j·n_j| (w_j·n_j) A_j n_j       (pointing into the face, along −n_j)
//
// while leeward faces take none. The piece gets F = Σ F_j at its centre of mass and the torque
// T = Σ (c_j − x) × F_j. A flat plate of area A face-on to a wind W thus feels ½ ρ C W² A.
// The forces are held constant over the substep (explicit in the drag, Bullet's semi-implicit
// Euler for the motion).
//
// Joints. Two pieces whose axis-aligned bounding boxes touch over an area (overlap within a
// tolerance along one axis and over more than the tolerance along the other two: exact for
// axis-aligned planks, the house generator's) are held by a btFixedConstraint at the centre of
// the contact patch; with "anchor_to_ground", a piece touching the ground is held to it the
// same way. Collisions between two jointed pieces are off while the joint holds. A joint
// breaks (for good) when, in one substep, the impulse of any of its six constraint rows
// reaches joint_breaking_force × dt (Bullet's breaking impulse threshold): for the linear
// rows, when the force it carries reaches joint_breaking_force. A broken joint is removed
// from the world, so the two pieces collide again.
//
// Ground. The ground is a static collider: a btStaticPlaneShape for a plane
// (GroundSurface::plane), a static triangle mesh for a surface that gives its triangles
// (GroundSurface::triangles).
#pragma once

#include "Bodies/WindField.h"
#include "Terrain/GroundSurface.h"
#include "Bodies/BodiesSettings.h"
#include "Vec.h"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace tf {

/// One rigid piece: a closed triangle surface (outward-oriented; an inward one is flipped).
struct SolidPiece {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Mass properties of a closed triangle surface of unit density (exact for the polyhedron).
struct MassProperties {
  double volume = 0.0;
  Vec3 centroid{0.0};
  glm::dmat3 inertia{0.0}; ///< about the centroid, for unit density
};
/// Throws tf::Error when the surface encloses no volume.
MassProperties massProperties(const SolidPiece &piece);

/// An axis-aligned box as a piece (12 triangles, outward).
SolidPiece boxPiece(const Vec3 &center, const Vec3 &halfExtents);

/// The procedural "house of planks" (solids.source "house"): four walls of horizontal planks
/// (n = ⌈H / plank_height⌉ rows of height H/n, thickness plank_thickness; the front and back
/// walls span the full width, the side walls fit between them) and a flat roof of planks
/// (⌈W / plank_height⌉ planks side by side along x, each spanning the depth) resting on the
/// walls; the floor's centre at `position`'s foot on `ground`.
std::vector<SolidPiece> houseOfPlanks(const SolidsSettings &settings, const GroundSurface &ground);

/// Per-frame output: every piece's triangles in world coordinates.
struct SolidsOutput {
  std::vector<Vec3> points;                  ///< the pieces' vertices, piece after piece
  std::vector<std::array<int, 3>> triangles; ///< into points
  std::vector<std::int64_t> pointPieceId;    ///< "PieceId" per point
  std::vector<Vec3> pointVelocity;           ///< "Velocity" per point: v + ω × (p − x)
  std::vector<std::uint8_t> pointBroken;     ///< "Broken" per point (of its piece)
  std::vector<std::int64_t> cellPieceId;     ///< "PieceId" per triangle
  std::vector<std::uint8_t> cellBroken;      ///< "Broken" per triangle: 1 once a joint of the piece broke
};

class SolidsSystem {
public:
  /// Validates the settings (tf::Error naming "solids.<key>"), computes every piece's mass
  /// properties (tf::Error naming the piece when it has no volume), builds the Bullet world:
  /// the bodies, the joints, the ground collider. `dt` > 0: the fixed step.
  SolidsSystem(const SolidsSettings &settings, std::vector<SolidPiece> pieces,
               const GroundSurface &ground, double dt);
  ~SolidsSystem();
  SolidsSystem(const SolidsSystem &) = delete;
  SolidsSystem &operator=(const SolidsSystem &) = delete;

  const SolidsSettings &settings() const { return settings_; }
  std::size_t pieceCount() const { return pieces_.size(); }
  std::size_t jointCount() const;
  std::size_t brokenJointCount() const;
  /// Joints between two pieces (not to the ground) and to the ground.
  std::size_t groundJointCount() const;

  /// Pieces held together by intact joints between pieces form a cluster (the ground not
  /// counted): 1 for an intact house, the piece count once every joint is broken.
  std::size_t clusterCount() const;

  /// One step of the fixed dt: the drag of `wind` on every piece, then Bullet's step.
  void step(const WindField &wind);
  /// Adds an external force (N) at piece i's centre of mass for the next step only (tests).
  void applyForce(std::size_t piece, const Vec3 &force);

  double mass(std::size_t piece) const;
  Vec3 centerOfMass(std::size_t piece) const;
  Vec3 velocity(std::size_t piece) const;
  Vec3 angularVelocity(std::size_t piece) const;
  /// The centre of mass at the start.
  Vec3 initialCenterOfMass(std::size_t piece) const;
  /// Whether a joint of the piece has broken.
  bool broken(std::size_t piece) const;
  /// The drag force and torque `wind` puts on the piece now (the model above).
  void drag(const WindField &wind, std::size_t piece, Vec3 &force, Vec3 &torque) const;

  /// Every piece's transformed geometry.
  void output(SolidsOutput &out) const;

private:
  struct World;
  SolidsSettings settings_;
  std::vector<SolidPiece> pieces_;
  double dt_ = 0.0;
  std::unique_ptr<World> world_;
};

} // namespace tf
