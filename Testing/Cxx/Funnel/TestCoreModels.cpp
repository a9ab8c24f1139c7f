// The core of maximum wind and the downdraft (theory.md §3.3): each vortex-core law's v_θ(r)
// against its closed form, its peak value and position, continuity at r_c, the point-vortex
// limit far out, the "biot_savart" scaling on a straight core against the local law, the
// stream surfaces r − f(z) = const along particle paths for every law and both signs of α,
// the Shtern profile of a vortex sink (Re < 0), and the scene keys.
//
// Every expected value is written here from the formulas of theory.md §3.3, not taken from the
// code's output.
#include "Bodies/WindField.h"
#include "Core/Filament.h"
#include "Error.h"
#include "Funnel/FlowField.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/ProfileKeyframes.h"
#include "Funnel/ProfilePresets.h"
#include "Scene/Scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

using namespace tf;

namespace {

constexpr double kLength = 1000.0; // m
constexpr int kSegments = 64;
constexpr double kGamma = 2.0e4;   // m²/s
constexpr double kRadius = 40.0;   // m: the cylinder profile f(z) = 40
constexpr double kKappa = 0.75;    // r_c = 30 m

const CoreModel kLaws[] = {CoreModel::Rankine, CoreModel::BurgersRott, CoreModel::Vatistas};

const char *lawName(CoreModel m) {
  switch (m) {
  case CoreModel::Filament: return "filament";
  case CoreModel::Rankine: return "rankine";
  case CoreModel::BurgersRott: return "burgers_rott";
  case CoreModel::Vatistas: return "vatistas";
  }
  return "?";
}

Vec3 toVec(const double *p) { return Vec3(p[0], p[1], p[2]); }

Filament straightCore() {
  Filament f;
  for (int i = 0; i <= kSegments; ++i)
    f.points.emplace_back(0.0, 0.0, kLength * i / kSegments);
  f.baseAnchored = true;
  return f;
}

FilamentParams coreParams(double gamma = kGamma) {
  FilamentParams p;
  p.circulation = gamma;
  p.coreRadius = 5e-4 * kLength; // a = 0.5 m, δ² = e^{-3/2} a²
  return p;
}

FunnelSettings settings(CoreModel model, SwirlMode swirl, double alpha = 300.0,
                        double kappa = kKappa) {
  FunnelSettings s;
  s.alpha = alpha;
  s.swirl = swirl;
  s.coreModel = model;
  s.maxWindRadius = kappa;
  return s;
}

ProfileKeyframes cylinder(double r = kRadius) {
  return ProfileKeyframes({{0.0, {Vec2(0.0, r), Vec2(kLength, r)}}});
}

// The laws of theory.md §3.3, written out: v_θ(r) for circulation Γ and core radius r_c.
double closedForm(CoreModel m, double r, double rc, double gamma = kGamma) {
  const double point = gamma / (2.0 * kPi * r);
  switch (m) {
  case CoreModel::Rankine:
    return r < rc ? gamma * r / (2.0 * kPi * rc * rc) : point;
  case CoreModel::BurgersRott: {
    const double r0 = rc / 1.12091; // the published constant: the peak lands at r_c to 4e-6
    return point * (1.0 - std::exp(-r * r / (r0 * r0)));
  }
  case CoreModel::Vatistas:
    return gamma * r / (2.0 * kPi * std::sqrt(rc * rc * rc * rc + r * r * r * r));
  case CoreModel::Filament:
    break;
  }
  return 0.0;
}

// v_θ of the flow at distance r from the straight core, at height z, direction φ.
double swirlAt(const FlowField &ff, double r, double z = 400.0, double phi = 0.7) {
  const Vec3 er(std::cos(phi), std::sin(phi), 0.0), et(-std::sin(phi), std::cos(phi), 0.0);
  const Vec3 x = Vec3(0.0, 0.0, z) + r * er;
  return glm::dot(toVec(flowVelocity(ff, x.x, x.y, x.z).velocity), et);
}

// The maximum of a unimodal g on [a, b] by golden-section search: (position, value).
std::pair<double, double> goldenMax(const std::function<double(double)> &g, double a, double b) {
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - phi * (b - a), d = a + phi * (b - a);
  double gc = g(c), gd = g(d);
  for (int i = 0; i < 200 && b - a > 1e-10 * (a + b); ++i) {
    if (gc > gd) {
      b = d;
      d = c;
      gd = gc;
      c = b - phi * (b - a);
      gc = g(c);
    } else {
      a = c;
      c = d;
      gc = gd;
      d = a + phi * (b - a);
      gd = g(d);
    }
  }
  const double x = 0.5 * (a + b);
  return {x, g(x)};
}

Vec3 flowAt(const FlowField &ff, const Vec3 &x) {
  return toVec(flowVelocity(ff, x.x, x.y, x.z).velocity);
}

} // namespace

// ---- The laws --------------------------------------------------------------------------------

TEST(CoreModels, LocalSwirlIsEachLawsClosedForm) {
  // A straight core and the cylinder profile: r_c = κ f = 30 m everywhere. From the axis to
  // 20 r_c, v·e_θ is the law to round-off (Burgers–Rott: the published r₀ = r_c/1.12091 against
  // the engine's 1.1209064, a relative 3.6e-6 in r₀, at most 1e-5 of the swirl).
  const double rc = kKappa * kRadius;
  for (CoreModel m : kLaws)
    for (double gamma : {kGamma, -kGamma}) {
      FlowFieldStorage storage;
      const FlowField ff = makeFlowField(storage, straightCore(), coreParams(gamma),
                                         settings(m, SwirlMode::Local), cylinder(), 0.0);
      for (double r : {0.05, 1.0, 7.5, 15.0, 29.0, 30.0, 31.0, 45.0, 60.0, 120.0, 600.0}) {
        const double expected = closedForm(m, r, rc, gamma);
        const double tol = (m == CoreModel::BurgersRott ? 1e-5 : 1e-12) * std::abs(expected);
        EXPECT_NEAR(swirlAt(ff, r), expected, tol) << lawName(m) << " r = " << r;
      }
    }
}

TEST(CoreModels, PeakValueAndPositionAreTheLaws) {
  // Rankine Γ/(2π r_c) at r_c; Burgers–Rott 0.7153 Γ/(2π r_c) at r_c; Vatistas (n = 2)
  // Γ/(2π r_c √2) at r_c. The maximum of the engine's v_θ(r) found by a golden-section search
  // on [0.2 r_c, 5 r_c] (Rankine's is the kink itself). Tolerances: 1e-4 of the value (the
  // published 0.7153 has 4 digits) and 1e-4 r_c in position (a flat top leaves the search a
  // position error of about √(round-off) ~ 1e-8 relative).
  for (double kappa : {0.5, 1.0, 2.0}) {
    const double rc = kappa * kRadius;
    const double unit = kGamma / (2.0 * kPi * rc);
    const struct {
      CoreModel m;
      double peak;
    } cases[] = {{CoreModel::Rankine, unit},
                 {CoreModel::BurgersRott, 0.7153 * unit},
                 {CoreModel::Vatistas, unit / std::sqrt(2.0)}};
    for (const auto &c : cases) {
      FlowFieldStorage storage;
      const FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                         settings(c.m, SwirlMode::Local, 300.0, kappa), cylinder(), 0.0);
      const auto best = goldenMax([&](double r) { return swirlAt(ff, r); }, 0.2 * rc, 5.0 * rc);
      EXPECT_NEAR(best.first / rc, 1.0, 1e-4) << lawName(c.m) << " κ = " << kappa;
      EXPECT_NEAR(best.second / c.peak, 1.0, 1e-4) << lawName(c.m) << " κ = " << kappa;
      // and nothing anywhere is faster (the axis included: q is finite there).
      for (double r = 0.0; r < 30.0 * rc; r += 0.01 * rc)
        EXPECT_LE(swirlAt(ff, r), c.peak * (1.0 + 1e-4)) << lawName(c.m) << " r = " << r;
    }
  }
}

TEST(CoreModels, ContinuousAtTheCoreRadius) {
  // v_θ(r_c ± h) differ by O(h): |Δv| ≤ 2 h max|v'| with max|v'| ≤ Γ/(2π r_c²) for every law
  // (Rankine: Γ/(2π r_c²) inside, Γ/(2π r_c²) outside at r_c). h = 1e-6 r_c.
  const double rc = kKappa * kRadius;
  for (CoreModel m : kLaws) {
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                       settings(m, SwirlMode::Local), cylinder(), 0.0);
    const double h = 1e-6 * rc;
    const double jump = std::abs(swirlAt(ff, rc + h) - swirlAt(ff, rc - h));
    EXPECT_LE(jump, 2.0 * h * kGamma / (2.0 * kPi * rc * rc) * (1.0 + 1e-6)) << lawName(m);
    // The whole velocity too (v_r, v_z are smooth in r).
    const Vec3 a = flowAt(ff, Vec3(rc - h, 0.0, 400.0)), b = flowAt(ff, Vec3(rc + h, 0.0, 400.0));
    EXPECT_LE(glm::length(b - a), 1e-5 * glm::length(a)) << lawName(m);
  }
}

TEST(CoreModels, PointVortexFarOut) {
  // Far from the core every law is Γ/(2π r): Rankine exactly beyond r_c, Burgers–Rott to
  // e^{−(r/r₀)²}, Vatistas to 1 − 1/√(1 + (r_c/r)⁴) ≈ (r_c/r)⁴/2 (6e-6 at 20 r_c). The bound:
  // 1e-5 at r = 20 r_c, 1e-9 at 200 r_c (v_r, v_z → α f'/r, α/r likewise, to (λ r_c/r)²/2).
  const double rc = kKappa * kRadius;
  for (CoreModel m : kLaws) {
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                       settings(m, SwirlMode::Local, 300.0), cylinder(), 0.0);
    for (double k : {20.0, 200.0}) {
      const double r = k * rc;
      const double point = kGamma / (2.0 * kPi * r);
      EXPECT_NEAR(swirlAt(ff, r) / point, 1.0, k == 20.0 ? 1e-5 : 1e-9) << lawName(m);
      const Vec3 v = flowAt(ff, Vec3(r, 0.0, 400.0));
      EXPECT_NEAR(v.z / (300.0 / r), 1.0, 0.5 / (k * k) * 1.01) << lawName(m);
    }
  }
}

TEST(CoreModels, FilamentLawIsThePapers) {
  // "filament": Γ/(2π r̃), r̃ = √(r² + δ²), and v_z = α/r̃: κ has no effect.
  const FilamentParams p = coreParams();
  for (double kappa : {0.5, 2.0}) {
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, straightCore(), p,
                                       settings(CoreModel::Filament, SwirlMode::Local, 300.0, kappa),
                                       cylinder(), 0.0);
    for (double r : {0.3, 5.0, 30.0, 90.0}) {
      const double rt = std::sqrt(r * r + p.delta2());
      EXPECT_NEAR(swirlAt(ff, r), kGamma / (2.0 * kPi * rt), 1e-12 * kGamma / (2.0 * kPi * rt));
      EXPECT_NEAR(flowAt(ff, Vec3(r, 0.0, 400.0)).z, 300.0 / rt, 1e-12 * 300.0 / rt);
    }
  }
}

TEST(CoreModels, UpdraftIsRegularizedAtTheCoreRadius) {
  // v_z = α/r̃_f, v_r = α f'/r̃_f, r̃_f = √(r² + δ² + (λ r_c)²), λ = 1: at the axis α/r_c (not
  // α/δ), finite for every law; on a cone f' = 0.17.
  const ProfileKeyframes cone({{0.0, {Vec2(0.0, 30.0), Vec2(kLength, 200.0)}}});
  const FilamentParams p = coreParams();
  for (CoreModel m : kLaws) {
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, straightCore(), p,
                                       settings(m, SwirlMode::Local, 300.0, 1.0), cone, 0.0);
    for (double z : {0.0, 200.0, 700.0})
      for (double r : {0.0, 2.0, 50.0}) {
        const double f = 30.0 + 0.17 * z;
        const double rtf = std::sqrt(r * r + p.delta2() + f * f);
        const Vec3 v = flowAt(ff, Vec3(r, 0.0, z));
        EXPECT_NEAR(v.z, 300.0 / rtf, 1e-9 * 300.0 / rtf) << lawName(m) << " " << r << " " << z;
        if (r > 0.0) {
          EXPECT_NEAR(v.x, 300.0 * 0.17 / rtf, 1e-9 * 300.0 / rtf) << lawName(m) << " " << r << " " << z;
        }
      }
  }
}

TEST(CoreModels, BiotSavartScalingOnAStraightCoreIsTheLocalLaw) {
  // The core from the ground to L with its image is the straight filament on [−L, L], whose
  // regularized velocity is Γ/(4π) r/(r² + δ²) [cos α₊ + cos α₋] (TestFunnel, closed form);
  // scaled by the law's ratio to the regularized line vortex Γ r/(2π (r² + δ²)), the
  // "biot_savart" swirl is the local law times ½ [cos α₊ + cos α₋], to round-off; far from
  // the top (z ≤ L/2, r ≤ 60 m) that factor is within 4e-3 of 1.
  const double rc = kKappa * kRadius, L = kLength;
  const FilamentParams p = coreParams();
  const double d2 = p.delta2();
  for (CoreModel m : kLaws) {
    FlowFieldStorage sb, sl;
    const FlowField bs = makeFlowField(sb, straightCore(), p, settings(m, SwirlMode::BiotSavart),
                                       cylinder(), 0.0);
    const FlowField local = makeFlowField(sl, straightCore(), p, settings(m, SwirlMode::Local),
                                          cylinder(), 0.0);
    for (double r : {1.0, 10.0, 30.0, 60.0})
      for (double z : {0.0, 100.0, 500.0}) {
        const double cp = (L - z) / std::sqrt((L - z) * (L - z) + r * r + d2);
        const double cm = (L + z) / std::sqrt((L + z) * (L + z) + r * r + d2);
        const double law = closedForm(m, r, rc);
        const double vb = swirlAt(bs, r, z), vl = swirlAt(local, r, z);
        const double tolLaw = (m == CoreModel::BurgersRott ? 1e-5 : 1e-11) * law;
        EXPECT_NEAR(vb, law * 0.5 * (cp + cm), tolLaw) << lawName(m) << " " << r << " " << z;
        EXPECT_NEAR(vb / vl, 1.0, 4e-3) << lawName(m) << " " << r << " " << z;
        // The axial and radial flow do not depend on the swirl mode.
        const Vec3 a = flowAt(bs, Vec3(r, 0.0, z)), b = flowAt(local, Vec3(r, 0.0, z));
        EXPECT_NEAR(a.z, b.z, 1e-12 * std::abs(b.z));
        EXPECT_NEAR(a.x, b.x, 1e-12 * std::abs(b.z));
      }
    // On the axis: finite, swirl 0.
    const FlowSample axis = flowVelocity(bs, 0.0, 0.0, 300.0);
    for (double c : axis.velocity)
      EXPECT_TRUE(std::isfinite(c));
  }
}

TEST(CoreModels, DebrisAndSolidsSeeTheSameFlow) {
  // The bodies' air (Bodies/WindField.h) is the funnel flow itself, the core law included.
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                     settings(CoreModel::Vatistas, SwirlMode::Local), cylinder(), 0.0);
  const FlowFieldWind wind(ff);
  for (double r : {3.0, 30.0, 90.0}) {
    const Vec3 w = wind.velocity(Vec3(r, 0.0, 200.0));
    EXPECT_NEAR(w.y, closedForm(CoreModel::Vatistas, r, kKappa * kRadius), 1e-12 * kGamma);
  }
}

// ---- Stream surfaces and the downdraft --------------------------------------------------------

namespace {

// RK4 from points released on r = f(z) (+ offset): the largest |r − f(z) − offset| along the
// path, and the path's z travel. The particle runs until it leaves [zLow, zHigh] or `time` s.
struct PathResult {
  double drift = 0.0, travel = 0.0;
  bool down = true, up = true; // every step moved down / up along z
};

PathResult followPath(const FlowField &ff, double z0, double phi, double offset, double zLow,
                      double zHigh, double time, double dt) {
  double f, fp;
  profileAt(ff, z0, f, fp);
  Vec3 x = Vec3(0.0, 0.0, z0) + (f + offset) * Vec3(std::cos(phi), std::sin(phi), 0.0);
  PathResult out;
  double t = 0.0;
  while (t < time && x.z > zLow && x.z < zHigh) {
    const Vec3 k1 = flowAt(ff, x);
    const Vec3 k2 = flowAt(ff, x + 0.5 * dt * k1);
    const Vec3 k3 = flowAt(ff, x + 0.5 * dt * k2);
    const Vec3 k4 = flowAt(ff, x + dt * k3);
    const Vec3 next = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    out.down = out.down && next.z < x.z;
    out.up = out.up && next.z > x.z;
    x = next;
    t += dt;
    const FlowSample s = flowVelocity(ff, x.x, x.y, x.z);
    out.drift = std::max(out.drift, std::abs(s.psi / ff.alpha - offset));
  }
  out.travel = x.z - z0;
  return out;
}

} // namespace

TEST(CoreModels, StreamSurfacesStayExactForEveryLawAndBothSigns) {
  // dr/dz = v_r/v_z = f'(z) whatever r̃_f is, so Ψ/α = r − f(z) is conserved along every path:
  // the hour-glass profile (f' of both signs), released on the profile and 10 m inside it,
  // RK4 with dt = 0.02 s. α > 0 climbs, α < 0 (a downdraft) sinks along the same surfaces.
  // Bound 1e-6 m (the filament law's test measures 1e-8 m).
  const ProfileKeyframes profile({{0.0, presetProfile(ProfilePreset::HourGlass, kLength, 120.0)}});
  for (CoreModel m : {CoreModel::Filament, CoreModel::Rankine, CoreModel::BurgersRott, CoreModel::Vatistas})
    for (double alpha : {1500.0, -1500.0}) {
      FlowFieldStorage storage;
      const FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                         settings(m, SwirlMode::Local, alpha, 1.0), profile, 0.0);
      for (double offset : {0.0, -10.0})
        for (double z0 : {150.0, 500.0, 850.0}) {
          const PathResult p = followPath(ff, z0, 1.1, offset, 10.0, kLength - 10.0, 60.0, 0.02);
          EXPECT_LT(p.drift, 1e-6) << lawName(m) << " α = " << alpha << " z0 = " << z0;
          if (alpha > 0.0) {
            EXPECT_TRUE(p.up) << lawName(m);
            EXPECT_GT(p.travel, 100.0) << lawName(m);
          } else {
            EXPECT_TRUE(p.down) << lawName(m);
            EXPECT_LT(p.travel, -100.0) << lawName(m);
          }
        }
    }
}

TEST(CoreModels, DowndraftPointsDownAndInwardWhereTheFunnelWidens) {
  // α < 0: v_z = α/r̃_f < 0 along the core's tangent, v_r = α f'/r̃_f: on a cone (f' = 0.17 > 0)
  // the sinking air moves inward, the exact opposite of the updraft's v_r and v_z, with the
  // same swirl (Γ unchanged).
  const ProfileKeyframes cone({{0.0, {Vec2(0.0, 30.0), Vec2(kLength, 200.0)}}});
  for (CoreModel m : {CoreModel::Filament, CoreModel::Vatistas}) {
    FlowFieldStorage su, sd;
    const FlowField up = makeFlowField(su, straightCore(), coreParams(),
                                       settings(m, SwirlMode::Local, 400.0), cone, 0.0);
    const FlowField down = makeFlowField(sd, straightCore(), coreParams(),
                                         settings(m, SwirlMode::Local, -400.0), cone, 0.0);
    for (double r : {5.0, 40.0, 150.0})
      for (double z : {50.0, 600.0}) {
        const Vec3 a = flowAt(up, Vec3(r, 0.0, z)), b = flowAt(down, Vec3(r, 0.0, z));
        EXPECT_LT(b.z, 0.0);
        EXPECT_LT(b.x, 0.0); // inward
        EXPECT_NEAR(b.z, -a.z, 1e-12 * a.z);
        EXPECT_NEAR(b.x, -a.x, 1e-12 * a.z);
        EXPECT_NEAR(b.y, a.y, 1e-12 * std::abs(a.y));
        EXPECT_NEAR(flowVelocity(down, r, 0.0, z).psi, -flowVelocity(up, r, 0.0, z).psi,
                    1e-9 * 400.0 * r);
      }
  }
}

TEST(CoreModels, ShternSinkProfileIsItsStreamFunctionsZeroSet) {
  // Shtern's stream function with Re < 0 (a vortex sink): z(r) = (W_c r²/2 + W_p r⁴/4 +
  // W_r r^{Re+2}/(Re+2))/Re is accepted; the samples satisfy the formula; with Re = −2 the
  // r^{Re+2}/(Re+2) term is its limit W_r ln r. Then the profile scaled to a funnel carries a
  // downdraft (α < 0) along its stream surfaces.
  const double Wc = -1.0, Wp = -0.5, Wr = -0.2, Re = -3.0, rMin = 0.35, rMax = 1.0;
  const std::vector<Vec2> zr = presetProfileShtern(Wc, Wp, Wr, Re, rMin, rMax, 12);
  ASSERT_EQ(zr.size(), 12u);
  for (std::size_t k = 0; k < zr.size(); ++k) {
    const double r = rMin + (rMax - rMin) * double(k) / 11.0;
    const double z = (Wc * r * r / 2.0 + Wp * std::pow(r, 4) / 4.0 + Wr * std::pow(r, Re + 2.0) / (Re + 2.0)) / Re;
    EXPECT_NEAR(zr[k].y, r, 1e-15);
    EXPECT_NEAR(zr[k].x, z, 1e-13 * std::max(1.0, std::abs(z)));
  }
  const std::vector<Vec2> logCase = presetProfileShtern(-1.0, 0.5, -0.2, -2.0, 0.35, 1.0, 6);
  for (const Vec2 &p : logCase) {
    const double r = p.y;
    EXPECT_NEAR(p.x, (-r * r / 2.0 + 0.5 * std::pow(r, 4) / 4.0 - 0.2 * std::log(r)) / -2.0, 1e-13);
  }
  EXPECT_THROW((void)presetProfileShtern(Wc, Wp, Wr, 0.0, rMin, rMax, 12), Error);
  // Scaled to a 1 km funnel of 60 m base radius, with a downdraft.
  const double zBase = zr.front().x, span = zr.back().x - zBase;
  std::vector<Vec2> scaled;
  for (const Vec2 &p : zr)
    scaled.emplace_back((p.x - zBase) / span * kLength, p.y / rMin * 60.0);
  const ProfileKeyframes profile({{0.0, scaled}});
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                     settings(CoreModel::Vatistas, SwirlMode::Local, -1500.0, 1.0),
                                     profile, 0.0);
  for (double z0 : {300.0, 700.0, 950.0}) {
    const PathResult p = followPath(ff, z0, 0.4, 0.0, 10.0, kLength - 5.0, 60.0, 0.02);
    EXPECT_LT(p.drift, 1e-6) << z0;
    EXPECT_TRUE(p.down) << z0;
    EXPECT_LT(p.travel, -100.0) << z0;
  }
}

// ---- Scene keys ---------------------------------------------------------------------------------

TEST(CoreModels, SceneKeysReadValidateAndRoundTrip) {
  const Scene d = parseScene("{}");
  EXPECT_EQ(d.funnel.coreModel, CoreModel::Vatistas);
  EXPECT_EQ(d.funnel.maxWindRadius, 1.0);
  const Scene s = parseScene(
      R"({"funnel": {"core_model": "burgers_rott", "max_wind_radius": 0.6, "alpha": -250}})");
  EXPECT_EQ(s.funnel.coreModel, CoreModel::BurgersRott);
  EXPECT_EQ(s.funnel.maxWindRadius, 0.6);
  EXPECT_EQ(s.funnel.alpha, -250.0);
  const Scene back = parseScene(sceneToJson(s));
  EXPECT_EQ(back.funnel.coreModel, CoreModel::BurgersRott);
  EXPECT_EQ(back.funnel.maxWindRadius, 0.6);
  EXPECT_EQ(back.funnel.alpha, -250.0);
  auto message = [](const std::string &json) {
    try {
      (void)parseScene(json);
    } catch (const Error &e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string model = message(R"({"funnel": {"core_model": "lamb"}})");
  EXPECT_NE(model.find("funnel.core_model"), std::string::npos) << model;
  EXPECT_NE(model.find("vatistas"), std::string::npos) << model;
  for (const char *bad : {R"({"funnel": {"max_wind_radius": 0}})", R"({"funnel": {"max_wind_radius": 11}})",
                          R"({"funnel": {"max_wind_radius": -1}})"}) {
    const std::string m = message(bad);
    EXPECT_NE(m.find("funnel.max_wind_radius"), std::string::npos) << m;
    EXPECT_NE(m.find("(0, 10]"), std::string::npos) << m;
  }
  const std::string zero = message(R"({"funnel": {"alpha": 0}})");
  EXPECT_NE(zero.find("funnel.alpha"), std::string::npos) << zero;
  EXPECT_NE(message(R"({"funnel": {"alpha": -2e7}})").find("funnel.alpha"), std::string::npos);
}

// ---- The picture of theory.md §3.3 ----------------------------------------------------------------

TEST(CoreModels, CurvesOfThePictureAreTheEngines) {
  // v_θ(r) of the four laws, Γ = 2e4 m²/s, r_c = 30 m, from flowVelocity (local swirl, straight
  // core): Documentation/images/core_models.png is drawn from these values
  // (scripts/plot_core_models.py), written as CSV to $TWISTERFORGE_CORE_MODELS_CSV when set.
  // Checked here: every law's curve is the point vortex beyond 10 r_c (to 1e-3) and the
  // filament law is the fastest one inside r_c.
  const double rc = kKappa * kRadius;
  const CoreModel all[] = {CoreModel::Filament, CoreModel::Rankine, CoreModel::BurgersRott,
                           CoreModel::Vatistas};
  std::vector<double> radii;
  for (int k = 0; k <= 600; ++k)
    radii.push_back(0.25 * k);
  std::vector<std::vector<double>> curves;
  for (CoreModel m : all) {
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                       settings(m, SwirlMode::Local), cylinder(), 0.0);
    std::vector<double> v;
    for (double r : radii)
      v.push_back(swirlAt(ff, r));
    curves.push_back(v);
    const double far = 10.0 * rc;
    EXPECT_NEAR(swirlAt(ff, far) / (kGamma / (2.0 * kPi * far)), 1.0, 1e-3) << lawName(m);
  }
  for (std::size_t i = 1; i < radii.size() && radii[i] < rc; ++i)
    for (std::size_t m = 1; m < curves.size(); ++m)
      EXPECT_GT(curves[0][i], curves[m][i]) << radii[i];
  if (const char *path = std::getenv("TWISTERFORGE_CORE_MODELS_CSV")) {
    std::FILE *out = std::fopen(path, "w");
    ASSERT_NE(out, nullptr) << path;
    std::fprintf(out, "# Gamma=%g r_c=%g\nr,filament,rankine,burgers_rott,vatistas\n", kGamma, rc);
    for (std::size_t i = 0; i < radii.size(); ++i)
      std::fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g\n", radii[i], curves[0][i], curves[1][i],
                   curves[2][i], curves[3][i]);
    std::fclose(out);
  }
}
