// A continuous funnel (theory.md §3.1, the profile's C¹ extension): the velocity around a bent
// core whose arc length runs past the profile's top z, probed densely across the profile's
// two ends and the core's two ends, has no jump above the field's own variation between
// neighbouring samples; the snapshot's tabulated profile (FunnelFlow.h profileAt) continues
// beyond its table with the blended keyframes' extension (against ProfileKeyframes, whose
// extension TestProfile checks against its closed form), f' its exact derivative. The same
// probe on the old constant extension (the snapshot's extension terms removed: f' = 0 past the
// ends) sees the jump, so the test can fail.
#include "Core/Filament.h"
#include "Core/FilamentFrames.h"
#include "Funnel/FlowField.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/ProfileKeyframes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace tf;

namespace {

constexpr double kLength = 1000.0; // m, the core's arc length
constexpr int kSegments = 64;

Vec3 toVec(const double *p) { return Vec3(p[0], p[1], p[2]); }

// The bent core of TestFunnel: 64 equal segments, leaving the ground vertically and bending
// over in a turning plane (polar angle 1.8 s/L, azimuth 3 s/L at arc length s).
Filament bentCore() {
  Filament f;
  const double l = kLength / kSegments;
  Vec3 q(0.0);
  f.points.push_back(q);
  for (int i = 0; i < kSegments; ++i) {
    const double s = (i + 0.5) * l;
    const double beta = 1.8 * s / kLength, gamma = 3.0 * s / kLength;
    q += l * Vec3(std::sin(beta) * std::cos(gamma), std::sin(beta) * std::sin(gamma), std::cos(beta));
    f.points.push_back(q);
  }
  f.baseAnchored = true;
  return f;
}

FilamentParams coreParams() {
  FilamentParams p;
  p.circulation = 2.0e4;
  p.coreRadius = 0.5;
  return p;
}

// A profile from z = 100 m to z = 600 m (the core is 1000 m long), narrowing outward at both
// ends (both fading lengths shortened) and two keyframes of different ranges, blended at
// t = 0.4: the extension is a sum of terms of different lengths.
ProfileKeyframes profile() {
  return ProfileKeyframes({{0.0, {Vec2(100.0, 40.0), Vec2(350.0, 90.0), Vec2(600.0, 70.0)}},
                           {1.0, {Vec2(100.0, 50.0), Vec2(300.0, 80.0), Vec2(500.0, 100.0),
                                  Vec2(600.0, 60.0)}}});
}
constexpr double kTime = 0.4;

// The largest |v(x_{k+1}) − v(x_k)| / |v(x_k)| along a line.
template <class Field>
double lineJump(const Field &field, const Vec3 &from, const Vec3 &direction, double length,
                double spacing) {
  const int n = int(std::ceil(length / spacing));
  double worst = 0.0;
  Vec3 previous = field(from);
  for (int k = 1; k <= n; ++k) {
    const Vec3 v = field(from + (length * k / n) * direction);
    worst = std::max(worst, glm::length(v - previous) / glm::length(previous));
    previous = v;
  }
  return worst;
}

// The probe: lines along the core's tangent, 80 m long, at r = 15, 30, 60 m in 8 directions,
// centred on the core's points at arc length 0 (its base), 100 m (the profile's bottom end),
// 600 m (the profile's top end, inside the core) and 1000 m (the core's top end). Returns the
// largest jump at the spacings 4 cm and 2 cm.
struct Probe {
  double at4 = 0.0, at2 = 0.0;
};

Probe probe(const FlowField &ff, const Filament &f, const FilamentGeometry &g) {
  auto field = [&](const Vec3 &x) { return toVec(flowVelocity(ff, x.x, x.y, x.z).velocity); };
  Probe out;
  const double l = kLength / kSegments;
  for (double s : {0.0, 100.0, 600.0, kLength}) {
    // The core's point and tangent at arc length s (on a segment: the chord's point, the
    // vertex's frame; the probe only needs a line near the core crossing arc length s).
    const int i = std::min(int(std::lround(s / l)), kSegments);
    const Vec3 t = toVec(ff.tangent + 3 * i);
    const Vec3 n0 = glm::normalize(g.normal[std::size_t(i)] - glm::dot(g.normal[std::size_t(i)], t) * t);
    const Vec3 centre = f.points[std::size_t(i)] + (s - i * l) * t;
    for (double r : {15.0, 30.0, 60.0})
      for (int a = 0; a < 8; ++a) {
        const double phi = 2.0 * kPi * (a + 0.25) / 8.0;
        const Vec3 from = centre + r * (std::cos(phi) * n0 + std::sin(phi) * glm::cross(t, n0)) - 40.0 * t;
        out.at4 = std::max(out.at4, lineJump(field, from, t, 80.0, 0.04));
        out.at2 = std::max(out.at2, lineJump(field, from, t, 80.0, 0.02));
      }
  }
  return out;
}

} // namespace

TEST(ContinuousFunnel, TableContinuesWithTheKeyframesExtension) {
  // Beyond the table (z < 100 m, z > 600 m) the snapshot's f and f' are the blended
  // keyframes' (ProfileKeyframes: each keyframe's own C¹ extension), f' the derivative of f
  // (central differences), and f and f' continuous at the table's end nodes.
  const ProfileKeyframes kf = profile();
  FunnelSettings funnel;
  funnel.alpha = 1000.0;
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, bentCore(), coreParams(), funnel, kf, kTime);
  EXPECT_EQ(ff.nTop, 2); // one term per keyframe: their fading lengths differ
  EXPECT_EQ(ff.nBottom, 2);
  for (double u : {0.0, 1e-6, 0.3, 5.0, 40.0, 400.0, 1e5}) {
    for (double z : {600.0 + u, 100.0 - u}) {
      double f, fp;
      profileAt(ff, z, f, fp);
      EXPECT_NEAR(f, kf.radius(kTime, z), 1e-10 * f) << z;
      EXPECT_NEAR(fp, kf.slope(kTime, z), 1e-12) << z;
      const double h = 1e-4;
      double fa, fb, dummy;
      profileAt(ff, z + h, fa, dummy);
      profileAt(ff, z - h, fb, dummy);
      if (u > 2 * h) {
        EXPECT_NEAR(fp, (fa - fb) / (2 * h), 1e-7) << z;
      }
    }
  }
  for (double end : {100.0, 600.0}) {
    double f0, fp0, f1, fp1;
    profileAt(ff, end - 1e-9, f0, fp0);
    profileAt(ff, end + 1e-9, f1, fp1);
    EXPECT_NEAR(f0, f1, 1e-8) << end;
    EXPECT_NEAR(fp0, fp1, 1e-8) << end;
  }
}

TEST(ContinuousFunnel, VelocityHasNoJumpAtTheProfilesOrTheCoresEnds) {
  // The probe (above) around the bent core, α = 1000 m²/s so that the radial flow α f'/r̃ is a
  // good part of the speed, in both swirl modes. A continuous field varies smoothly: its
  // largest relative change between samples 4 cm apart is at the level spacing / r
  // (0.27 % at r = 15 m), and halving the spacing halves it. A jump does not shrink.
  // The constant extension of old (f' = 0 past the ends: the snapshot without its extension
  // terms) jumps by α f'_e / r̃ at the profile's ends; the probe must see it.
  const Filament f = bentCore();
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  for (SwirlMode swirl : {SwirlMode::BiotSavart, SwirlMode::Local}) {
    FunnelSettings funnel;
    funnel.alpha = 1000.0;
    funnel.swirl = swirl;
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(), funnel, profile(), kTime);
    ASSERT_GT(ff.arcLength[kSegments], ff.zMin + (ff.nProfile - 1) * ff.dz + 300.0);
    const Probe smooth = probe(ff, f, g);
    FlowField constant = ff;
    constant.nTop = constant.nBottom = 0; // f' = 0 beyond the table
    const Probe kinked = probe(constant, f, g);
    const char *name = swirl == SwirlMode::BiotSavart ? "biot_savart" : "local";
    std::printf("[ measured ] %s swirl, largest jump between samples (profile ends at 100 m and "
                "600 m, core ends at 0 and 1000 m): C1 extension %.3f %% at 4 cm, %.3f %% at 2 cm; "
                "constant extension %.3f %% at 4 cm, %.3f %% at 2 cm\n",
                name, 100.0 * smooth.at4, 100.0 * smooth.at2, 100.0 * kinked.at4, 100.0 * kinked.at2);
    EXPECT_LE(smooth.at4, 0.01) << name;
    EXPECT_LE(smooth.at2, 0.6 * smooth.at4) << name; // it shrinks with the spacing: smooth
    EXPECT_GT(kinked.at4, 0.02) << name;              // the probe sees a jump ...
    EXPECT_GT(kinked.at2, 0.8 * kinked.at4) << name;  // ... which does not shrink
  }
}
