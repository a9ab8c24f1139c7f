#include "Bodies/Solids.h"

#include "Error.h"
#include "Format.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tf {

namespace {

inline btVector3 bt(const Vec3 &v) { return btVector3(v.x, v.y, v.z); }
inline Vec3 tfv(const btVector3 &v) { return Vec3(v.x(), v.y(), v.z()); }

/// A piece's surface triangle in the body frame, for the drag.
struct DragFace {
  Vec3 centroid; // body frame
  Vec3 normal;   // body frame, unit, outward
  double area;
};

} // namespace

MassProperties massProperties(const SolidPiece &piece) {
  // Signed tetrahedra (o, a, b, c) of every triangle against a reference point o inside the
  // piece's bounding box (less round-off than the origin): volume d/6, first moment
  // d/24 (a + b + c), second moment (covariance) d · A C Aᵀ with A = [a b c] and
  // C = [[2,1,1],[1,2,1],[1,1,2]] / 120, the canonical tetrahedron's.
  MassProperties mp;
  if (piece.vertices.empty() || piece.triangles.empty())
    throw Error("solids: a piece has no triangles");
  Vec3 lo = piece.vertices[0], hi = piece.vertices[0];
  for (const Vec3 &v : piece.vertices) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  // Closed: every edge is used by exactly two triangles, once in each direction.
  {
    std::vector<std::pair<std::int64_t, std::int64_t>> edges;
    edges.reserve(3 * piece.triangles.size());
    const std::int64_t nv = std::int64_t(piece.vertices.size());
    for (const auto &t : piece.triangles)
      for (int k = 0; k < 3; ++k) {
        const std::int64_t a = t[k], b = t[(k + 1) % 3];
        if (a < 0 || a >= nv)
          throw Error("solids: a piece's triangle refers to vertex " + std::to_string(a) +
                      ", allowed range [0, " + std::to_string(nv - 1) + "]");
        edges.emplace_back(a, b);
      }
    std::sort(edges.begin(), edges.end());
    for (const auto &e : edges) {
      const auto reverse = std::make_pair(e.second, e.first);
      if (!std::binary_search(edges.begin(), edges.end(), reverse) ||
          std::upper_bound(edges.begin(), edges.end(), e) - std::lower_bound(edges.begin(), edges.end(), e) != 1)
        throw Error("solids: a piece's triangles do not form a closed, consistently oriented "
                    "surface (edge " + std::to_string(e.first) + "-" + std::to_string(e.second) +
                    " is not shared by exactly two triangles of opposite directions)");
    }
  }
  const Vec3 o = 0.5 * (lo + hi);
  const glm::dmat3 canonical = glm::dmat3(2, 1, 1, 1, 2, 1, 1, 1, 2) * (1.0 / 120.0);
  double volume = 0.0;
  Vec3 moment(0.0);
  glm::dmat3 cov(0.0);
  const int nv = int(piece.vertices.size());
  for (const auto &t : piece.triangles) {
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= nv)
        throw Error("solids: a piece's triangle refers to vertex " + std::to_string(t[k]) +
                    ", allowed range [0, " + std::to_string(nv - 1) + "]");
    const Vec3 a = piece.vertices[t[0]] - o, b = piece.vertices[t[1]] - o,
               c = piece.vertices[t[2]] - o;
    const double d = glm::dot(a, glm::cross(b, c));
    volume += d / 6.0;
    moment += (d / 24.0) * (a + b + c);
    const glm::dmat3 A(a, b, c); // columns a, b, c
    cov += d * (A * canonical * glm::transpose(A));
  }
  if (volume < 0.0) { // inward-oriented surface: the same solid, all signs flipped
    volume = -volume;
    moment = -moment;
    cov = -cov;
  }
  double extent = glm::length(hi - lo);
  if (!(volume > 1e-12 * extent * extent * extent) || !std::isfinite(volume))
    throw Error("solids: a piece encloses no volume (its triangles must form a closed surface)");
  const Vec3 c = moment / volume; // relative to o
  const glm::dmat3 cc = cov - volume * glm::outerProduct(c, c);
  const double tr = cc[0][0] + cc[1][1] + cc[2][2];
  mp.volume = volume;
  mp.centroid = o + c;
  mp.inertia = tr * glm::dmat3(1.0) - cc;
  return mp;
}

SolidPiece boxPiece(const Vec3 &c, const Vec3 &h) {
  SolidPiece p;
  for (int k = 0; k < 8; ++k)
    p.vertices.push_back(c + Vec3((k & 1) ? h.x : -h.x, (k & 2) ? h.y : -h.y, (k & 4) ? h.z : -h.z));
  // Outward triangles of the six faces (vertex k: bit 0 = +x, bit 1 = +y, bit 2 = +z).
  p.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, // −z, +z
                 {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3}, // −y, +y
                 {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}}; // −x, +x
  return p;
}

std::vector<SolidPiece> houseOfPlanks(const SolidsSettings &s, const GroundSurface &ground) {
  // The settings are those validateScene() accepts (the plank rules included): not checked again.
  double z0 = 0.0;
  Vec3 n;
  if (!ground.heightAt(s.position.x, s.position.y, z0, n))
    throw Error("solids: \"solids.position\" = " + formatVector(s.position) +
                    " lies outside the ground",
                "solids.position", formatVector(s.position));
  const double W = s.houseSize.x, D = s.houseSize.y, H = s.houseSize.z;
  const double t = s.plankThickness;
  const int rows = std::max(1, int(std::ceil(H / s.plankHeight - 1e-9)));
  std::vector<double> zRow(rows + 1);
  for (int r = 0; r <= rows; ++r)
    zRow[r] = z0 + H * double(r) / rows;
  const double cx = s.position.x, cy = s.position.y;
  const double x0 = cx - 0.5 * W, x1 = cx + 0.5 * W, y0 = cy - 0.5 * D, y1 = cy + 0.5 * D;
  auto box = [](double ax, double bx, double ay, double by, double az, double bz) {
    return boxPiece(Vec3(0.5 * (ax + bx), 0.5 * (ay + by), 0.5 * (az + bz)),
                    Vec3(0.5 * (bx - ax), 0.5 * (by - ay), 0.5 * (bz - az)));
  };
  // Boxes from their corner coordinates, so touching faces share their coordinates exactly.
  std::vector<SolidPiece> pieces;
  for (int r = 0; r < rows; ++r) {
    pieces.push_back(box(x0, x1, y0, y0 + t, zRow[r], zRow[r + 1]));         // front (−y)
    pieces.push_back(box(x0, x1, y1 - t, y1, zRow[r], zRow[r + 1]));         // back (+y)
    pieces.push_back(box(x0, x0 + t, y0 + t, y1 - t, zRow[r], zRow[r + 1])); // left (−x)
    pieces.push_back(box(x1 - t, x1, y0 + t, y1 - t, zRow[r], zRow[r + 1])); // right (+x)
  }
  const int roof = std::max(1, int(std::ceil(W / s.plankHeight - 1e-9)));
  for (int k = 0; k < roof; ++k) {
    const double a = x0 + W * double(k) / roof, b = x0 + W * double(k + 1) / roof;
    pieces.push_back(box(a, b, y0, y1, zRow[rows], zRow[rows] + t));
  }
  return pieces;
}

// ---------------------------------------------------------------------------------------------

struct SolidsSystem::World {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};

  std::unique_ptr<btCollisionShape> groundShape;
  std::unique_ptr<btTriangleMesh> groundMesh;
  std::unique_ptr<btRigidBody> groundBody;

  struct Body {
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
    double mass = 0.0;
    std::vector<DragFace> faces;
    std::vector<Vec3> localVertices; // the piece's vertices in the body frame
    Vec3 initialCom{0.0};
    Vec3 external{0.0};
    bool broken = false;
  };
  std::vector<Body> bodies;

  struct Joint {
    std::unique_ptr<btFixedConstraint> constraint;
    int a = -1, b = -1; // b = −1: the ground
    bool broken = false;
  };
  std::vector<Joint> joints;

  std::vector<Vec3> force, torque; // drag per piece, scratch

  ~World() {
    for (Joint &j : joints)
      if (j.constraint && !j.broken)
        world.removeConstraint(j.constraint.get());
    for (Body &b : bodies)
      if (b.body) // a constructor that threw part-way leaves the later bodies unmade
        world.removeRigidBody(b.body.get());
    if (groundBody)
      world.removeRigidBody(groundBody.get());
  }
};

namespace {

/// The box of a piece's vertices.
void bounds(const SolidPiece &p, Vec3 &lo, Vec3 &hi) {
  lo = hi = p.vertices[0];
  for (const Vec3 &v : p.vertices) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
}

btTransform pivotFrame(const btRigidBody &body, const Vec3 &pivot) {
  btTransform world;
  world.setIdentity();
  world.setOrigin(bt(pivot));
  return body.getCenterOfMassTransform().inverse() * world;
}

} // namespace

SolidsSystem::SolidsSystem(const SolidsSettings &settings, std::vector<SolidPiece> pieces,
                           const GroundSurface &ground, double dt)
    : settings_(settings), pieces_(std::move(pieces)), dt_(dt), world_(std::make_unique<World>()) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw Error("solids: the step dt must be in (0, inf) s, got " + formatNumber(dt));
  World &w = *world_;
  w.world.setGravity(btVector3(0.0, 0.0, -settings_.gravity));
  w.world.getSolverInfo().m_numIterations = 20;

  // The ground collider.
  GroundPlane plane;
  std::vector<Vec3> gv;
  std::vector<std::array<int, 3>> gt;
  if (ground.asPlane(plane)) {
    const Vec3 nn = glm::normalize(plane.normal);
    w.groundShape = std::make_unique<btStaticPlaneShape>(bt(nn), glm::dot(nn, plane.point));
  } else if (ground.meshTriangles(gv, gt) && !gt.empty()) {
    w.groundMesh = std::make_unique<btTriangleMesh>(true, false);
    for (const auto &t : gt)
      w.groundMesh->addTriangle(bt(gv[t[0]]), bt(gv[t[1]]), bt(gv[t[2]]));
    w.groundShape = std::make_unique<btBvhTriangleMeshShape>(w.groundMesh.get(), true);
  } else {
    throw Error("solids: the ground is neither a plane nor a triangle mesh");
  }
  w.groundShape->setMargin(0.0);
  {
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, w.groundShape.get());
    info.m_friction = settings_.friction;
    info.m_restitution = settings_.restitution;
    w.groundBody = std::make_unique<btRigidBody>(info);
    w.world.addRigidBody(w.groundBody.get());
  }

  // The bodies.
  w.bodies.resize(pieces_.size());
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    SolidPiece &p = pieces_[i];
    MassProperties mp;
    try {
      mp = massProperties(p);
    } catch (const Error &e) {
      throw Error(std::string(e.what()) + " (piece " + std::to_string(i) + ")");
    }
    // Orient outward: the signed volume of the given triangles must be positive.
    {
      double signedVolume = 0.0;
      for (const auto &t : p.triangles)
        signedVolume += glm::dot(p.vertices[t[0]] - mp.centroid,
                                 glm::cross(p.vertices[t[1]] - mp.centroid,
                                            p.vertices[t[2]] - mp.centroid));
      if (signedVolume < 0.0)
        for (auto &t : p.triangles)
          std::swap(t[1], t[2]);
    }
    const double mass = settings_.density * mp.volume;
    btMatrix3x3 inertia(mp.inertia[0][0], mp.inertia[1][0], mp.inertia[2][0], mp.inertia[0][1],
                        mp.inertia[1][1], mp.inertia[2][1], mp.inertia[0][2], mp.inertia[1][2],
                        mp.inertia[2][2]);
    btMatrix3x3 rot;
    inertia.diagonalize(rot, 1e-12, 64); // old = rot · diag · rotᵀ: rot's columns are the axes
    const btVector3 principal(inertia[0][0] * settings_.density, inertia[1][1] * settings_.density,
                              inertia[2][2] * settings_.density);
    btTransform start(rot, bt(mp.centroid));

    World::Body &b = w.bodies[i];
    b.mass = mass;
    b.initialCom = mp.centroid;
    const btTransform toLocal = start.inverse();
    Vec3 llo(INFINITY), lhi(-INFINITY);
    for (const Vec3 &v : p.vertices) {
      const Vec3 l = tfv(toLocal * bt(v));
      b.localVertices.push_back(l);
      llo = glm::min(llo, l);
      lhi = glm::max(lhi, l);
    }
    for (const auto &t : p.triangles) {
      const Vec3 &a = b.localVertices[t[0]], &c1 = b.localVertices[t[1]],
                 &c2 = b.localVertices[t[2]];
      const Vec3 cr = glm::cross(c1 - a, c2 - a);
      const double len = glm::length(cr);
      if (len <= 0.0)
        continue; // a degenerate triangle takes no wind
      b.faces.push_back({(a + c1 + c2) / 3.0, cr / len, 0.5 * len});
    }
    const Vec3 ext = lhi - llo;
    const double thinnest = std::min({ext.x, ext.y, ext.z});
    const double margin = std::min(0.01, 0.1 * thinnest);
    // A box (8 vertices filling their local bounding box): Bullet's box shape, whose margin
    // lies inside; otherwise the convex hull (its margin adds outside).
    const double boxVolume = ext.x * ext.y * ext.z;
    if (p.vertices.size() == 8 && std::abs(boxVolume - mp.volume) <= 1e-9 * boxVolume) {
      auto shape = std::make_unique<btBoxShape>(bt(0.5 * ext));
      shape->setMargin(margin);
      b.shape = std::move(shape);
    } else {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const Vec3 &l : b.localVertices)
        hull->addPoint(bt(l), false);
      hull->recalcLocalAabb();
      hull->setMargin(margin);
      b.shape = std::move(hull);
    }
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, b.shape.get(), principal);
    info.m_startWorldTransform = start;
    info.m_friction = settings_.friction;
    info.m_restitution = settings_.restitution;
    b.body = std::make_unique<btRigidBody>(info);
    b.body->setActivationState(DISABLE_DEACTIVATION);
    w.world.addRigidBody(b.body.get());
  }

  // The joints: touching pieces, and pieces on the ground.
  std::vector<Vec3> lo(pieces_.size()), hi(pieces_.size());
  Vec3 slo(INFINITY), shi(-INFINITY);
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    bounds(pieces_[i], lo[i], hi[i]);
    slo = glm::min(slo, lo[i]);
    shi = glm::max(shi, hi[i]);
  }
  const double tol = pieces_.empty() ? 0.0 : std::max(1e-9, 1e-7 * glm::length(shi - slo));
  const double threshold = settings_.jointBreakingForce * dt_;
  auto addJoint = [&](int a, int b, const Vec3 &pivot) {
    World::Joint j;
    j.a = a;
    j.b = b;
    btRigidBody &ra = *w.bodies[a].body;
    btRigidBody &rb = b >= 0 ? *w.bodies[b].body : *w.groundBody;
    j.constraint = std::make_unique<btFixedConstraint>(ra, rb, pivotFrame(ra, pivot),
                                                       pivotFrame(rb, pivot));
    j.constraint->setBreakingImpulseThreshold(threshold);
    w.world.addConstraint(j.constraint.get(), true);
    w.joints.push_back(std::move(j));
  };
  for (std::size_t i = 0; i < pieces_.size(); ++i)
    for (std::size_t k = i + 1; k < pieces_.size(); ++k) {
      const Vec3 a = glm::max(lo[i], lo[k]), b = glm::min(hi[i], hi[k]);
      const Vec3 overlap = b - a;
      if (overlap.x < -tol || overlap.y < -tol || overlap.z < -tol)
        continue;
      const int area = (overlap.x > tol) + (overlap.y > tol) + (overlap.z > tol);
      if (area < 2)
        continue;
      addJoint(int(i), int(k), 0.5 * (a + b));
    }
  if (settings_.anchorToGround)
    for (std::size_t i = 0; i < pieces_.size(); ++i) {
      Vec3 sum(0.0);
      int touching = 0;
      for (const Vec3 &v : pieces_[i].vertices)
        if (ground.heightAbove(v) <= tol) {
          sum += v;
          ++touching;
        }
      if (touching >= 3)
        addJoint(int(i), -1, sum / double(touching));
    }
  w.force.resize(pieces_.size());
  w.torque.resize(pieces_.size());
}

SolidsSystem::~SolidsSystem() = default;

std::size_t SolidsSystem::jointCount() const { return world_->joints.size(); }

std::size_t SolidsSystem::brokenJointCount() const {
  std::size_t n = 0;
  for (const auto &j : world_->joints)
    n += j.broken;
  return n;
}

std::size_t SolidsSystem::groundJointCount() const {
  std::size_t n = 0;
  for (const auto &j : world_->joints)
    n += j.b < 0;
  return n;
}

std::size_t SolidsSystem::clusterCount() const {
  std::vector<int> parent(pieces_.size());
  for (std::size_t i = 0; i < parent.size(); ++i)
    parent[i] = int(i);
  auto find = [&parent](int i) {
    while (parent[i] != i)
      i = parent[i] = parent[parent[i]];
    return i;
  };
  std::size_t clusters = pieces_.size();
  for (const auto &j : world_->joints) {
    if (j.broken || j.b < 0)
      continue;
    const int a = find(j.a), b = find(j.b);
    if (a != b) {
      parent[a] = b;
      --clusters;
    }
  }
  return clusters;
}

void SolidsSystem::drag(const WindField &wind, std::size_t piece, Vec3 &force,
                        Vec3 &torque) const {
  const World::Body &b = world_->bodies[piece];
  const btTransform &T = b.body->getCenterOfMassTransform();
  const Vec3 x = tfv(T.getOrigin());
  const btMatrix3x3 &R = T.getBasis();
  const Vec3 v = tfv(b.body->getLinearVelocity());
  const Vec3 omega = tfv(b.body->getAngularVelocity());
  const double half = 0.5 * settings_.airDensity * settings_.dragCoefficient;
  force = Vec3(0.0);
  torque = Vec3(0.0);
  for (const DragFace &f : b.faces) {
    const Vec3 arm = tfv(R * bt(f.centroid));
    const Vec3 n = tfv(R * bt(f.normal));
    const Vec3 c = x + arm;
    const Vec3 rel = wind.velocity(c) - (v + glm::cross(omega, arm));
    const double wn = glm::dot(rel, n);
    if (wn >= 0.0)
      continue; // leeward
    const Vec3 F = (half * std::abs(wn) * wn * f.area) * n;
    force += F;
    torque += glm::cross(arm, F);
  }
}

void SolidsSystem::applyForce(std::size_t piece, const Vec3 &force) {
  world_->bodies.at(piece).external += force;
}

void SolidsSystem::step(const WindField &wind) {
  World &w = *world_;
  const long n = long(w.bodies.size());
#pragma omp parallel for schedule(static) if (n > 512)
  for (long i = 0; i < n; ++i)
    drag(wind, std::size_t(i), w.force[i], w.torque[i]);
  for (long i = 0; i < n; ++i) {
    World::Body &b = w.bodies[i];
    b.body->applyCentralForce(bt(w.force[i] + b.external));
    b.body->applyTorque(bt(w.torque[i]));
    b.external = Vec3(0.0);
  }
  w.world.stepSimulation(dt_, 0, dt_);
  for (World::Joint &j : w.joints) {
    if (j.broken || j.constraint->isEnabled())
      continue;
    j.broken = true;
    w.world.removeConstraint(j.constraint.get());
    w.bodies[j.a].broken = true;
    if (j.b >= 0)
      w.bodies[j.b].broken = true;
  }
  for (long i = 0; i < n; ++i) {
    const btVector3 &p = w.bodies[i].body->getCenterOfMassPosition();
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw Error("solids: piece " + std::to_string(i) + " has a non-finite position");
  }
}

double SolidsSystem::mass(std::size_t piece) const { return world_->bodies.at(piece).mass; }
Vec3 SolidsSystem::centerOfMass(std::size_t piece) const {
  return tfv(world_->bodies.at(piece).body->getCenterOfMassPosition());
}
Vec3 SolidsSystem::velocity(std::size_t piece) const {
  return tfv(world_->bodies.at(piece).body->getLinearVelocity());
}
Vec3 SolidsSystem::angularVelocity(std::size_t piece) const {
  return tfv(world_->bodies.at(piece).body->getAngularVelocity());
}
Vec3 SolidsSystem::initialCenterOfMass(std::size_t piece) const {
  return world_->bodies.at(piece).initialCom;
}
bool SolidsSystem::broken(std::size_t piece) const { return world_->bodies.at(piece).broken; }

void SolidsSystem::output(SolidsOutput &out) const {
  out = SolidsOutput();
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const World::Body &b = world_->bodies[i];
    const btTransform &T = b.body->getCenterOfMassTransform();
    const Vec3 x = tfv(T.getOrigin());
    const Vec3 v = tfv(b.body->getLinearVelocity());
    const Vec3 omega = tfv(b.body->getAngularVelocity());
    const int base = int(out.points.size());
    for (const Vec3 &l : b.localVertices) {
      const Vec3 p = tfv(T * bt(l));
      out.points.push_back(p);
      out.pointVelocity.push_back(v + glm::cross(omega, p - x));
      out.pointPieceId.push_back(std::int64_t(i));
      out.pointBroken.push_back(b.broken);
    }
    for (const auto &t : pieces_[i].triangles) {
      out.triangles.push_back({base + t[0], base + t[1], base + t[2]});
      out.cellPieceId.push_back(std::int64_t(i));
      out.cellBroken.push_back(b.broken);
    }
  }
}

} // namespace tf
