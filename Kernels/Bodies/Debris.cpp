#include "Bodies/Debris.h"

#include "CounterRandom.h"
#include "Error.h"
#include "Format.h"
#include "Funnel/FunnelFlow.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tf {

namespace {

/// What one piece needs to know about the physics, the same for every piece.
struct DebrisPhysics {
  double rhoCdOver8; // ρ C_d π / 8: k = rhoCdOver8 · s² / m  (A = π s²/4, k = ρ C_d A / (2m))
  Vec3 gravity;
  double liftoff2;   // (lift-off speed)²
  double restitution;
  double friction;
  double restSpeed;  // 2 g dt
};

inline Vec3 acceleration(const WindField &wind, const Vec3 &x, const Vec3 &v, double k,
                         const Vec3 &gravity) {
  const Vec3 w = wind.velocity(x) - v;
  return k * std::sqrt(glm::dot(w, w)) * w + gravity;
}

/// Coulomb friction with normal impulse J >= 0 (per unit mass) on the tangential part vt.
inline Vec3 applyFriction(const Vec3 &vt, double J, double mu) {
  const double speed = std::sqrt(glm::dot(vt, vt));
  const double dv = mu * J;
  if (speed <= dv)
    return Vec3(0.0);
  return vt * ((speed - dv) / speed);
}

/// Puts x back on the surface when it ended below it, removing the inward normal velocity with
/// friction. Returns true when the piece touched the ground (n: the surface normal there).
inline bool resolveContact(const GroundSurface &ground, Vec3 &x, Vec3 &v, double mu, Vec3 &n) {
  double zs = 0.0;
  if (!ground.heightAt(x.x, x.y, zs, n))
    return false;
  if (x.z >= zs)
    return false;
  x.z = zs;
  const double vn = glm::dot(v, n);
  if (vn < 0.0) {
    const Vec3 vt = v - vn * n;
    v = applyFriction(vt, -vn, mu);
  }
  return true;
}

/// One midpoint substep of length h with the ground rules. Returns true on a ground contact.
bool substep(const WindField &wind, const GroundSurface &ground, const DebrisPhysics &ph,
             double k, double h, Vec3 &x, Vec3 &v, Vec3 &contactNormal) {
  const Vec3 a0 = acceleration(wind, x, v, k, ph.gravity);
  const Vec3 xm = x + (0.5 * h) * v;
  const Vec3 vm = v + (0.5 * h) * a0;
  const Vec3 am = acceleration(wind, xm, vm, k, ph.gravity);
  Vec3 x1 = x + h * vm;
  Vec3 v1 = v + h * am;
  bool contact = false;
  GroundHit hit;
  if (ground.intersect(x, x1, hit)) {
    const Vec3 &n = hit.normal;
    const Vec3 vi = v + hit.t * (v1 - v);
    const double vn = glm::dot(vi, n);
    Vec3 vr = vi;
    if (vn < 0.0) {
      const double e = -vn > ph.restSpeed ? ph.restitution : 0.0;
      const double J = -(1.0 + e) * vn;
      const Vec3 vt = vi - vn * n;
      vr = applyFriction(vt, J, ph.friction) + (-e * vn) * n;
    }
    // The rest of the substep from the crossing, under the substep's mean acceleration.
    const double tau = (1.0 - hit.t) * h;
    const Vec3 abar = (v1 - v) / h;
    x1 = hit.point + tau * vr + (0.5 * tau * tau) * abar;
    v1 = vr + tau * abar;
    contact = true;
    contactNormal = n;
  }
  Vec3 n;
  if (resolveContact(ground, x1, v1, ph.friction, n)) {
    contact = true;
    contactNormal = n;
  }
  x = x1;
  v = v1;
  return contact;
}

void checkPiece(double mass, double size) {
  if (!(mass > 0.0) || !std::isfinite(mass))
    throw Error("debris: a piece's mass must be in (0, inf) kg, got " + formatNumber(mass));
  if (!(size > 0.0) || !std::isfinite(size))
    throw Error("debris: a piece's size must be in (0, inf) m, got " + formatNumber(size));
}

} // namespace

// The settings are those validateScene() accepts (Scene/SceneKeys.h): not checked again here.
DebrisSystem::DebrisSystem(const DebrisSettings &settings) : settings_(settings) {}

void DebrisSystem::clear() {
  position_.clear();
  velocity_.clear();
  mass_.clear();
  size_.clear();
  age_.clear();
  id_.clear();
  flying_.clear();
  nextId_ = 0;
  stats_ = DebrisStepStats();
}

void DebrisSystem::emitOnGround(const GroundSurface &ground, const Vec3 &center) {
  const int n = settings_.count;
  for (int i = 0; i < n; ++i) {
    double u[2];
    counterUniform2(settings_.seed, 0, std::uint32_t(i), 0, u);
    const double rho = settings_.emitRadius * std::sqrt(u[0]);
    const double theta = 2.0 * kPi * u[1];
    Vec3 p(center.x + rho * std::cos(theta), center.y + rho * std::sin(theta), 0.0);
    Vec3 normal;
    if (!ground.heightAt(p.x, p.y, p.z, normal)) {
      std::ostringstream msg;
      msg << "debris: emission point (" << formatNumber(p.x) << ", " << formatNumber(p.y)
          << ") lies outside the ground; move \"debris.emit_center\" or lower "
             "\"debris.emit_radius\"";
      throw Error(msg.str(), "debris.emit_center", "");
    }
    add(p, Vec3(0.0), settings_.mass, settings_.size, false);
  }
}

std::int64_t DebrisSystem::add(const Vec3 &position, const Vec3 &velocity, double mass,
                               double size, bool flying) {
  checkPiece(mass, size);
  position_.push_back(position);
  velocity_.push_back(flying ? velocity : Vec3(0.0));
  mass_.push_back(mass);
  size_.push_back(size);
  age_.push_back(0.0);
  id_.push_back(nextId_);
  flying_.push_back(flying ? 1 : 0);
  return nextId_++;
}

double DebrisSystem::dragFactor(std::size_t i) const {
  return settings_.airDensity * settings_.dragCoefficient * kPi / 8.0 * size_[i] * size_[i] /
         mass_[i];
}

void DebrisSystem::step(const WindField &wind, const GroundSurface &ground, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw Error("debris: the step dt must be in (0, inf) s, got " + formatNumber(dt));
  DebrisPhysics ph;
  ph.rhoCdOver8 = settings_.airDensity * settings_.dragCoefficient * kPi / 8.0;
  ph.gravity = Vec3(0.0, 0.0, -settings_.gravity);
  ph.liftoff2 = settings_.liftoffSpeed * settings_.liftoffSpeed;
  ph.restitution = settings_.restitution;
  ph.friction = settings_.friction;
  ph.restSpeed = 2.0 * settings_.gravity * dt;

  const long n = long(position_.size());
  std::size_t flyingCount = 0, liftoffs = 0, landings = 0, collisions = 0, substeps = 0;
  long nonFinite = -1;
#pragma omp parallel for schedule(static) if (n > 256) reduction(+ : flyingCount, liftoffs, landings, collisions, substeps) reduction(max : nonFinite)
  for (long i = 0; i < n; ++i) {
    Vec3 x = position_[i];
    Vec3 v = velocity_[i];
    age_[i] += dt;
    if (!flying_[i]) {
      const Vec3 u = wind.velocity(x);
      if (glm::dot(u, u) <= ph.liftoff2)
        continue;
      flying_[i] = 1;
      ++liftoffs;
    }
    const double k = ph.rhoCdOver8 * size_[i] * size_[i] / mass_[i];
    const Vec3 w0 = wind.velocity(x) - v;
    const double drag = dt * k * std::sqrt(glm::dot(w0, w0));
    int m = 1;
    if (drag > kMaxDragNumber)
      m = int(std::min<double>(kMaxSubsteps, std::ceil(drag / kMaxDragNumber)));
    const double h = dt / m;
    bool contact = false;
    Vec3 normal(0.0, 0.0, 1.0);
    for (int s = 0; s < m; ++s) {
      Vec3 ns;
      if (substep(wind, ground, ph, k, h, x, v, ns)) {
        contact = true;
        normal = ns;
        ++collisions;
      }
    }
    substeps += std::size_t(m);
    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z) ||
        !std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      nonFinite = std::max(nonFinite, i);
    if (contact && glm::dot(v, v) < ph.restSpeed * ph.restSpeed) {
      const Vec3 u = wind.velocity(x);
      const double nz = normal.z;
      const bool holds = ph.friction * nz >= std::sqrt(std::max(0.0, 1.0 - nz * nz));
      if (glm::dot(u, u) <= ph.liftoff2 && holds) {
        v = Vec3(0.0);
        flying_[i] = 0;
        ++landings;
      }
    }
    flyingCount += flying_[i];
    position_[i] = x;
    velocity_[i] = v;
  }
  if (nonFinite >= 0) {
    std::ostringstream msg;
    msg << "debris: piece " << id_[std::size_t(nonFinite)]
        << " has a non-finite position or velocity (the flow is not finite there)";
    throw Error(msg.str());
  }
  stats_.flying = flyingCount;
  stats_.liftoffs = liftoffs;
  stats_.landings = landings;
  stats_.collisions = collisions;
  stats_.substeps = substeps;
}

DebrisState DebrisSystem::saveState() const {
  DebrisState s;
  s.position = position_;
  s.velocity = velocity_;
  s.mass = mass_;
  s.size = size_;
  s.age = age_;
  s.id = id_;
  s.flying = flying_;
  return s;
}

void DebrisSystem::restoreState(const DebrisState &s) {
  position_ = s.position;
  velocity_ = s.velocity;
  mass_ = s.mass;
  size_ = s.size;
  age_ = s.age;
  id_ = s.id;
  flying_ = s.flying;
  nextId_ = id_.empty() ? 0 : *std::max_element(id_.begin(), id_.end()) + 1;
}

void DebrisSystem::output(const DebrisOutput &out) const {
  const std::size_t n = count();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &x = position_[i];
    const Vec3 &v = velocity_[i];
    if (out.points) {
      out.points[3 * i] = x.x;
      out.points[3 * i + 1] = x.y;
      out.points[3 * i + 2] = x.z;
    }
    if (out.velocity) {
      out.velocity[3 * i] = v.x;
      out.velocity[3 * i + 1] = v.y;
      out.velocity[3 * i + 2] = v.z;
    }
    if (out.speed)
      out.speed[i] = glm::length(v);
    if (out.mass)
      out.mass[i] = mass_[i];
    if (out.size)
      out.size[i] = size_[i];
    if (out.id)
      out.id[i] = id_[i];
    if (out.age)
      out.age[i] = age_[i];
  }
}

} // namespace tf
