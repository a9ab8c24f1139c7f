// The particles' step over several core steps (theory.md §4.4) against known answers:
//  * the swirl-following substep (ParticleKernels.h frameBegin/frameEnd: RK2 in the frame
//    that turns with the swirl) on a potential vortex, whose circular orbits it follows
//    exactly at any step, and on a spiral inflow with a closed-form path, where it is second
//    order and far more accurate than the plain midpoint at the same step;
//  * its series for cos and sin against the library's;
//  * the core's carry (coreCarryAt, coreCarryPoint, coreCarryVelocity) on a rigidly turning
//    and translating core: the velocity it gives is the moved core's own flow to second order
//    in the turn, where the carry by translation alone is wrong to first order.
// Timings are not tested (Documentation/performance.md).
#include "Core/CurveResampling.h"
#include "Core/Filament.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/ProfileKeyframes.h"
#include "Particles/ParticleKernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

using namespace tf;

namespace {

// A vortex about the vertical line x = y = 0 with v_θ = Γ / (2π r), an inflow v_r = −a / r and
// an updraft w (a, w of the field: f.alpha, f.delta2); the sample carries its swirl frame
// (tangent ẑ, offset, v_θ / r) as the funnel flow's does.
#pragma omp declare target
inline FlowSample spiralSample(const FlowField &f, double x, double y, double z) {
  const double r2 = x * x + y * y;
  const double vt = f.circulation / (2.0 * kPi * r2); // v_θ / r
  const double vr = -f.alpha / r2;                    // v_r / r
  FlowSample s;
  s.velocity[0] = vr * x - vt * y;
  s.velocity[1] = vr * y + vt * x;
  s.velocity[2] = f.delta2;
  s.r = std::sqrt(r2);
  s.z = z;
  s.psi = 0.0;
  s.tangent[2] = 1.0;
  s.offset[0] = x;
  s.offset[1] = y;
  s.swirlRate = vt;
  return s;
}
struct SpiralFlow {
  static FlowSample sample(const FlowField &f, double x, double y, double z) {
    return spiralSample(f, x, y, z);
  }
};
#pragma omp end declare target

FlowField spiralField(double circulation, double inflow, double updraft) {
  FlowField f;
  f.circulation = circulation;
  f.alpha = inflow;
  f.delta2 = updraft;
  return f;
}

/// The closed form of the spiral: r² = r0² − 2 a t, θ = θ0 − Γ / (4π a) ln(r² / r0²)
/// (θ0 + Γ t / (2π r0²) for a = 0), z = z0 + w t.
Vec3 spiralAt(const FlowField &f, const Vec3 &p0, double t) {
  const double r02 = p0.x * p0.x + p0.y * p0.y, a = f.alpha, g = f.circulation;
  const double r2 = r02 - 2.0 * a * t;
  const double theta0 = std::atan2(p0.y, p0.x);
  const double theta = a == 0.0 ? theta0 + g * t / (2.0 * kPi * r02)
                                : theta0 - g / (4.0 * kPi * a) * std::log(r2 / r02);
  const double r = std::sqrt(r2);
  return {r * std::cos(theta), r * std::sin(theta), p0.z + f.delta2 * t};
}

/// One particle step of `interval` in n equal substeps, swirl-following or plain.
Vec3 stepOnce(const FlowField &f, const Vec3 &p0, double interval, int n, bool frame) {
  double x = p0.x, y = p0.y, z = p0.z;
  rk2SubstepStep<SpiralFlow>(f, interval, 0.0, n, x, y, z, nullptr, -1.0, nullptr, frame);
  return {x, y, z};
}

} // namespace

TEST(SwirlFrame, SeriesAreCosAndSin) {
  for (double phi = -1.0; phi <= 1.0; phi += 1.0 / 64.0) {
    double omc, s;
    frameCosSin(phi, omc, s);
    EXPECT_NEAR(s, std::sin(phi), 4e-16) << phi;
    EXPECT_NEAR(1.0 - omc, std::cos(phi), 4e-16) << phi;
    EXPECT_NEAR(omc, 2.0 * std::sin(0.5 * phi) * std::sin(0.5 * phi), 4e-16) << phi;
  }
}

TEST(SwirlFrame, PotentialVortexOrbitIsExactAtAnyStep) {
  // A pure swirl: the particle circles at its radius with ω = Γ / (2π r²). One substep that
  // turns it by 0.9 rad lands on the closed form to round-off; the plain midpoint misses by
  // more than r φ³ / 24 (r φ³ / 6 on a solid-body rotation).
  const FlowField f = spiralField(20000.0, 0.0, 0.0);
  const Vec3 p0(30.0, 0.0, 100.0);
  const double omega = f.circulation / (2.0 * kPi * 900.0);
  for (const double turn : {0.05, 0.3, 0.9}) {
    const double H = turn / omega;
    const Vec3 exact = spiralAt(f, p0, H);
    const Vec3 framed = stepOnce(f, p0, H, 1, true);
    const Vec3 plain = stepOnce(f, p0, H, 1, false);
    EXPECT_LT(glm::length(framed - exact), 1e-12 * 30.0) << turn;
    EXPECT_NEAR(std::hypot(framed.x, framed.y), 30.0, 1e-12 * 30.0) << turn;
    EXPECT_GT(glm::length(plain - exact), 30.0 * turn * turn * turn / 24.0) << turn;
  }
}

TEST(SwirlFrame, SpiralInflowIsSecondOrderAndBeatsTheMidpoint) {
  // Inflow, swirl and updraft together (the funnel's three parts): the closed form's end point
  // after 0.4 s. The swirl-following step's error falls by at least 3.5 when the substep halves
  // (second order or better), and is at least 20 times below the plain midpoint's at the same
  // substep.
  const FlowField f = spiralField(20000.0, 60.0, 12.0);
  const Vec3 p0(25.0, 5.0, 50.0);
  const double T = 0.4; // r² falls from 650 to 602 m², the particle turns by ~1.9 rad
  const Vec3 exact = spiralAt(f, p0, T);
  double previous = 0.0;
  for (const int n : {8, 16, 32}) {
    const Vec3 framed = stepOnce(f, p0, T, n, true);
    const Vec3 plain = stepOnce(f, p0, T, n, false);
    const double e = glm::length(framed - exact), ep = glm::length(plain - exact);
    EXPECT_LT(e, 2e-3) << n;
    EXPECT_LT(20.0 * e, ep) << n;
    if (previous > 0.0) {
      EXPECT_GT(previous / e, 3.5) << n;
    }
    previous = e;
  }
}

TEST(SwirlFrame, FallsBackToTheMidpointBeyondItsRange) {
  // A turn of more than kMaxFrameTurn in one substep: the plain midpoint, bit for bit.
  const FlowField f = spiralField(20000.0, 0.0, 0.0);
  const Vec3 p0(10.0, 0.0, 0.0);
  const double H = 1.5 * kMaxFrameTurn / (f.circulation / (2.0 * kPi * 100.0));
  const Vec3 a = stepOnce(f, p0, H, 1, true), b = stepOnce(f, p0, H, 1, false);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
}

namespace {

Vec3 rotateAbout(const Vec3 &axis, double angle, const Vec3 &v) {
  const Vec3 k = glm::normalize(axis);
  return v * std::cos(angle) + glm::cross(k, v) * std::sin(angle) +
         k * glm::dot(k, v) * (1.0 - std::cos(angle));
}

struct RigidCase {
  FlowFieldStorage storage0, storage1;
  FlowField f0, f1;
  std::vector<double> carry; // kCoreCarryStride a vertex
};

/// A straight tilted core in mid-air, local swirl, at τ = 0 (f0) and moved rigidly by τ of
/// the motion "translate by T, turn at Ω about vertex k" (f1), and the carry of that motion.
void rigidCase(RigidCase &c, const Vec3 &T, const Vec3 &Omega, double tau) {
  Filament core;
  const Vec3 base(0.0, 0.0, 300.0), dir = glm::normalize(Vec3(0.3, 0.1, 1.0));
  for (int i = 0; i <= 32; ++i)
    core.points.push_back(base + dir * (15.0 * i));
  core.baseAnchored = false;
  const int k = 16;
  FilamentParams params;
  params.circulation = 20000.0;
  params.coreRadius = 0.5;
  params.hasGround = false;
  FunnelSettings funnel;
  funnel.alpha = 300.0;
  funnel.swirl = SwirlMode::Local;
  const ProfileKeyframes profile(
      {ProfileKeyframes::Keyframe{0.0, {{0.0, 30.0}, {240.0, 35.0}, {480.0, 45.0}}}});
  c.f0 = makeFlowField(c.storage0, core, params, funnel, profile, 0.0);
  Filament moved = core;
  const Vec3 pk = core.points[k];
  const double angle = glm::length(Omega) * tau;
  for (Vec3 &p : moved.points)
    p = pk + T * tau + (angle > 0.0 ? rotateAbout(Omega, angle, p - pk) : p - pk);
  c.f1 = makeFlowField(c.storage1, moved, params, funnel, profile, 0.0);
  c.carry.assign(std::size_t(kCoreCarryStride) * core.points.size(), 0.0);
  for (std::size_t i = 0; i < core.points.size(); ++i) {
    const Vec3 u = T + glm::cross(Omega, core.points[i] - pk);
    double *q = &c.carry[std::size_t(kCoreCarryStride) * i];
    q[0] = u.x, q[1] = u.y, q[2] = u.z;
    q[9] = Omega.x, q[10] = Omega.y, q[11] = Omega.z;
  }
}

/// The carried snapshot's velocity at p, τ (as rk2SubstepStep samples it), with or without
/// the carry's rotation.
Vec3 carriedVelocity(const RigidCase &c, const Vec3 &p, double tau, bool turn) {
  const FlowSample a = flowVelocity(c.f0, p.x, p.y, p.z);
  double u[3], k[9], center[3];
  coreCarryAt(c.f0, c.carry.data(), a.z, u, k, center);
  if (!turn)
    k[6] = k[7] = k[8] = 0.0;
  double q[3] = {p.x - u[0] * tau, p.y - u[1] * tau, p.z - u[2] * tau};
  coreCarryPoint(k, center, tau, q);
  FlowSample b = flowVelocity(c.f0, q[0], q[1], q[2]);
  coreCarryVelocity(k, c.f0.wind, tau, b.velocity);
  return {b.velocity[0], b.velocity[1], b.velocity[2]};
}

} // namespace

TEST(CoreCarry, TurningCoreIsCarriedToSecondOrder) {
  // The core turns by Ω τ = 2e-3 rad about a vertex while it translates: at points 5 to 60 m
  // from it, the carried velocity is the moved core's own to O((Ω τ)²): at least 20 times
  // closer than the carry by translation alone (which misses the turn of the flow, O(Ω τ)),
  // and 4 times closer again when the turn halves.
  const Vec3 T(12.0, -4.0, 1.0), Omega(0.05, -0.08, 0.02);
  const double tau = 0.02;
  RigidCase big, small;
  rigidCase(big, T, Omega, tau);
  rigidCase(small, T, Omega, 0.5 * tau);
  const Vec3 dir = glm::normalize(Vec3(0.3, 0.1, 1.0));
  const Vec3 side = glm::normalize(glm::cross(dir, Vec3(0.0, 0.0, 1.0)));
  int checked = 0;
  for (const double r : {5.0, 15.0, 30.0, 60.0})
    for (const double s : {150.0, 240.0, 330.0})
      for (const double phi : {0.0, 2.0, 4.0}) {
        const Vec3 onAxis = Vec3(0.0, 0.0, 300.0) + dir * s;
        const Vec3 p = onAxis + r * rotateAbout(dir, phi, side);
        for (RigidCase *c : {&big, &small}) {
          const double t = c == &big ? tau : 0.5 * tau;
          const FlowSample exact = flowVelocity(c->f1, p.x, p.y, p.z);
          const Vec3 ve(exact.velocity[0], exact.velocity[1], exact.velocity[2]);
          const double full = glm::length(carriedVelocity(*c, p, t, true) - ve);
          const double shifted = glm::length(carriedVelocity(*c, p, t, false) - ve);
          EXPECT_LT(20.0 * full, shifted) << r << " " << s << " " << phi;
          if (c == &small) {
            const FlowSample e1 = flowVelocity(big.f1, p.x, p.y, p.z);
            const double fullBig =
              glm::length(carriedVelocity(big, p, tau, true) -
                          Vec3(e1.velocity[0], e1.velocity[1], e1.velocity[2]));
            EXPECT_GT(fullBig / full, 3.0) << r << " " << s << " " << phi;
          }
        }
        ++checked;
      }
  EXPECT_EQ(checked, 36);
}

TEST(CoreCarry, AnyGuessFindsTheBisectionsSpan) {
  // coreCarryAt looks from a guessed span (the sample's nearest segment) instead of bisecting:
  // whatever the guess, the carry at s must be the bisection's, bit for bit, at every arc
  // length (inside, at the vertices, before the start, beyond the end, NaN).
  RigidCase c;
  rigidCase(c, Vec3(12.0, -4.0, 1.0), Vec3(0.05, -0.08, 0.02), 0.01);
  for (std::size_t i = 0; i < c.carry.size(); ++i)
    c.carry[i] += 0.001 * double(i % 97); // every vertex's carry different
  const FlowField &f = c.f0;
  const int nv = f.nVertices;
  ASSERT_GE(nv, 3);
  std::vector<double> arcs = {-50.0, std::nan(""), f.arcLength[nv - 1] + 30.0};
  for (int i = 0; i < nv; ++i) {
    arcs.push_back(f.arcLength[i]);
    if (i + 1 < nv)
      arcs.push_back(0.3 * f.arcLength[i] + 0.7 * f.arcLength[i + 1]);
  }
  auto same = [](const double *a, const double *b, int n) {
    for (int k = 0; k < n; ++k)
      if (std::memcmp(&a[k], &b[k], sizeof(double)) != 0)
        return false;
    return true;
  };
  for (double s : arcs) {
    double u0[3], c0[9], p0[3];
    coreCarryAt(f, c.carry.data(), s, u0, c0, p0);
    for (int guess : {-3, -1, 0, 1, nv / 2, nv - 3, nv - 2, nv - 1, nv + 5}) {
      double u1[3], c1[9], p1[3];
      coreCarryAt(f, c.carry.data(), s, u1, c1, p1, guess);
      EXPECT_TRUE(same(u0, u1, 3) && same(c0, c1, 9) && same(p0, p1, 3))
          << "s " << s << " guess " << guess;
    }
  }
}
