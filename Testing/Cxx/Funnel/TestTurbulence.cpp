// The divergence-free turbulence (Kernels/Funnel/Turbulence.h, theory.md §3.7) against its
// defining properties, each by an independent calculation:
//  * divergence-free: central differences of u_turb, |∇·u| L / A below 1e-6 at points in the
//    free air and within the ground's ramp (a gradient field, not divergence-free, gives O(1)
//    with the same differences: the check can fail);
//  * no flow through the ground: u_turb · N = 0 on the ground plane to round-off (a tilted
//    plane), while the tangential part is not small;
//  * the amplitude: the RMS of |u_turb| over many points a length scale or more above the
//    ground is A (the normalisation kTurbulenceCurlRms, measured once) to the sampling error;
//  * the curl itself: u_turb against the curl of ρψ by central differences of the potential;
//  * off (A = 0) is the plain flow bit for bit, on is the plain flow plus u_turb;
//  * determinism: a turbulent simulation with 1 and 2 threads gives the same bits;
//  * bad keys: tf::Error naming the key and its range;
//  * the particle substeps resolve the length scale (closed-form counts).
#include "Core/CurveResampling.h"
#include "Core/Filament.h"
#include "Error.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/ProfileKeyframes.h"
#include "Funnel/Turbulence.h"
#include "GradientNoise.h"
#include "Particles/ParticleKernels.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace tf;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// A snapshot with turbulence only (no core: turbulenceVelocity reads only these numbers).
FlowField turbulentField(double amplitude, double length, bool ground) {
  FlowField ff;
  ff.turbulenceAmplitude = amplitude;
  ff.turbulenceLength = length;
  ff.turbulencePhase = 3.7;
  ff.turbulenceSeed = 20070805;
  ff.hasGround = ground ? 1 : 0;
  // A tilted ground plane through (5, −3, 2), so that no axis is special.
  const double n[3] = {0.3, -0.2, 1.0};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (int k = 0; k < 3; ++k)
    ff.groundNormal[k] = n[k] / len;
  ff.groundPoint[0] = 5.0;
  ff.groundPoint[1] = -3.0;
  ff.groundPoint[2] = 2.0;
  return ff;
}

void turb(const FlowField &ff, const double x[3], double u[3]) {
  turbulenceVelocity(ff, x[0], x[1], x[2], u);
}

double height(const FlowField &ff, const double x[3]) {
  double h = 0.0;
  for (int k = 0; k < 3; ++k)
    h += (x[k] - ff.groundPoint[k]) * ff.groundNormal[k];
  return h;
}

/// Distance of s from the nearest integer.
double offLattice(double s) { return std::abs(s - std::round(s)); }

/// Random points in a box of `side` lattice cells, at least `margin` (lattice units) from every
/// lattice face and from the ends of the ground ramp (h/L = ±1), where u_turb's second
/// derivatives jump (the noise and the ramp are C², u_turb C¹): central differences across such
/// a face have an error of the step times the jump, not the step squared.
std::vector<std::array<double, 3>> samplePoints(const FlowField &ff, int count, double side,
                                                double hMin, double hMax, unsigned seed,
                                                double margin) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double L = ff.turbulenceLength;
  std::vector<std::array<double, 3>> out;
  while (int(out.size()) < count) {
    std::array<double, 3> x = {side * L * (u(rng) - 0.5), side * L * (u(rng) - 0.5), 0.0};
    // Place it at a height in [hMin, hMax] above the plane along the vertical.
    const double target = hMin + (hMax - hMin) * u(rng);
    x[2] = ff.groundPoint[2];
    const double h0 = height(ff, x.data());
    x[2] += (target - h0) / ff.groundNormal[2];
    bool ok = true;
    for (int k = 0; k < 3; ++k)
      ok = ok && offLattice(x[k] / L) > margin;
    if (ff.hasGround)
      ok = ok && std::abs(std::abs(height(ff, x.data()) / L) - 1.0) > margin;
    if (ok)
      out.push_back(x);
  }
  return out;
}

/// The divergence of u_turb at x by central differences of step e, and the largest |∂u_i/∂x_i|.
double divergence(const FlowField &ff, const double x[3], double e, double &largestTerm) {
  double div = 0.0;
  largestTerm = 0.0;
  for (int k = 0; k < 3; ++k) {
    double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]}, up[3], um[3];
    xp[k] += e;
    xm[k] -= e;
    turb(ff, xp, up);
    turb(ff, xm, um);
    const double d = (up[k] - um[k]) / (2.0 * e);
    div += d;
    largestTerm = std::max(largestTerm, std::abs(d));
  }
  return div;
}

Filament straightCore() {
  Filament f;
  for (int i = 0; i <= 32; ++i)
    f.points.emplace_back(0.0, 0.0, 200.0 * i / 32.0);
  return f;
}

FilamentParams coreParams() {
  FilamentParams p;
  p.circulation = 3000.0;
  p.coreRadius = 0.2;
  p.hasGround = true;
  return p;
}

ProfileKeyframes profile() {
  return ProfileKeyframes(
      {ProfileKeyframes::Keyframe{0.0, {{0.0, 8.0}, {100.0, 12.0}, {200.0, 30.0}}}});
}

std::string errorOf(const std::string &doc) {
  try {
    (void)parseScene(doc);
  } catch (const Error &e) {
    return e.what();
  }
  return "(no error)";
}

} // namespace

TEST(Turbulence, DivergenceVanishesToRoundOff) {
  // Central differences of step e = 1e-5 L: truncation ~ e² u''' ~ 1e-10 A/L, round-off
  // ~ 1e-16 |u| / e ~ 1e-11 A/L. The bound 1e-6 on |∇·u| L / A leaves room for both, and the
  // individual terms ∂u_i/∂x_i are of order A/L (checked): the cancellation is real.
  for (const bool ground : {false, true}) {
    for (const double L : {0.7, 10.0, 250.0}) {
      const double A = 6.0;
      const FlowField ff = turbulentField(A, L, ground);
      const double e = 1e-5 * L;
      // Free air: heights −2 L to 6 L (with the ground: the ramp |h| < L and beyond).
      const auto pts = samplePoints(ff, 1500, 40.0, -2.0 * L, 6.0 * L, ground ? 11u : 12u, 1e-3);
      double worst = 0.0, termSum = 0.0;
      int inRamp = 0;
      for (const auto &x : pts) {
        double term;
        const double div = divergence(ff, x.data(), e, term);
        worst = std::max(worst, std::abs(div) * L / A);
        termSum += term * L / A;
        inRamp += std::abs(height(ff, x.data())) < L ? 1 : 0;
      }
      std::printf("[ divergence ] ground %d L = %g: max |div| L/A = %.3e, mean max |du_i/dx_i| L/A "
                  "= %.3f\n",
                  int(ground), L, worst, termSum / double(pts.size()));
      EXPECT_LT(worst, 1e-6) << "ground " << ground << " L " << L;
      EXPECT_GT(termSum / double(pts.size()), 0.3); // the terms themselves are O(A/L)
      if (ground) {
        EXPECT_GT(inRamp, 300); // the ramp is sampled
      }
    }
  }
}

TEST(Turbulence, TheSameDifferencesFlagAFieldThatIsNotDivergenceFree) {
  // The gradient of one channel, (A/C) ∇_p n₀, has divergence (A/C)/L · Δ_p n₀ ≠ 0: the same
  // central differences must see it (so the test above could fail).
  const double L = 10.0, A = 6.0;
  const FlowField ff = turbulentField(A, L, false);
  const auto pts = samplePoints(ff, 400, 40.0, 0.0, 10.0 * L, 5u, 1e-3);
  const double e = 1e-5 * L;
  auto grad = [&](const double x[3], double u[3]) {
    double g[4];
    gradientNoise4(ff.turbulenceSeed, 0, x[0] / L, x[1] / L, x[2] / L, ff.turbulencePhase, g);
    for (int k = 0; k < 3; ++k)
      u[k] = A / kTurbulenceCurlRms * g[k];
  };
  double mean = 0.0;
  for (const auto &x : pts) {
    double div = 0.0;
    for (int k = 0; k < 3; ++k) {
      double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]}, up[3], um[3];
      xp[k] += e;
      xm[k] -= e;
      grad(xp, up);
      grad(xm, um);
      div += (up[k] - um[k]) / (2.0 * e);
    }
    mean += std::abs(div) * L / A;
  }
  mean /= double(pts.size());
  EXPECT_GT(mean, 0.1);
}

TEST(Turbulence, IsTheCurlOfTheRampedPotential) {
  // u_turb = (A/C) L ∇×(ρψ), with ∇×(ρψ) here by central differences of ρψ (ψ from
  // gradientNoise4's values alone, ρ Bridson's ramp written out): the analytic gradients and
  // the ramp's chain rule are right. Agreement to 1e-7 A (the differences' error).
  const double L = 4.0, A = 3.0;
  const FlowField ff = turbulentField(A, L, true);
  auto potential = [&](const double x[3], double psi[3]) {
    const double s = std::min(1.0, std::max(-1.0, height(ff, x) / L));
    const double rho = s * (15.0 / 8.0 - 10.0 / 8.0 * s * s + 3.0 / 8.0 * s * s * s * s);
    for (int c = 0; c < 3; ++c)
      psi[c] = rho * gradientNoise4(ff.turbulenceSeed, std::uint32_t(c), x[0] / L, x[1] / L,
                                    x[2] / L, ff.turbulencePhase);
  };
  const auto pts = samplePoints(ff, 500, 20.0, -1.5 * L, 3.0 * L, 9u, 1e-3);
  const double e = 1e-5 * L;
  double worst = 0.0;
  for (const auto &x : pts) {
    double d[3][3]; // d[c][j] = ∂(ρψ_c)/∂x_j
    for (int j = 0; j < 3; ++j) {
      double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]}, pp[3], pm[3];
      xp[j] += e;
      xm[j] -= e;
      potential(xp, pp);
      potential(xm, pm);
      for (int c = 0; c < 3; ++c)
        d[c][j] = (pp[c] - pm[c]) / (2.0 * e);
    }
    const double s = A / kTurbulenceCurlRms * L;
    const double ref[3] = {s * (d[2][1] - d[1][2]), s * (d[0][2] - d[2][0]),
                           s * (d[1][0] - d[0][1])};
    double u[3];
    turb(ff, x.data(), u);
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs(u[k] - ref[k]) / A);
  }
  EXPECT_LT(worst, 1e-7);
}

TEST(Turbulence, NoFlowThroughTheGround) {
  // On the ground plane ρ = 0: u_turb = (A/C) ρ̂'(0) N × n, perpendicular to N. Its normal
  // component is round-off (|u|·1e-15), its tangential part of order A.
  const double L = 5.0, A = 8.0;
  const FlowField ff = turbulentField(A, L, true);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double worstNormal = 0.0, tangential2 = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    double x[3] = {200.0 * (u01(rng) - 0.5), 200.0 * (u01(rng) - 0.5), 0.0};
    // Onto the plane: z from the plane's equation (then h is round-off of the point's size).
    x[2] = ff.groundPoint[2] - ((x[0] - ff.groundPoint[0]) * ff.groundNormal[0] +
                                (x[1] - ff.groundPoint[1]) * ff.groundNormal[1]) /
                                   ff.groundNormal[2];
    double v[3];
    turb(ff, x, v);
    double vn = 0.0;
    for (int k = 0; k < 3; ++k)
      vn += v[k] * ff.groundNormal[k];
    worstNormal = std::max(worstNormal, std::abs(vn) / A);
    tangential2 += (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] - vn * vn) / (A * A);
  }
  std::printf("[ ground ] max |u.N|/A = %.3e, RMS tangential/A = %.3f\n", worstNormal,
              std::sqrt(tangential2 / n));
  EXPECT_LT(worstNormal, 1e-13);
  EXPECT_GT(std::sqrt(tangential2 / n), 0.05);
  // Just above the ground the normal part grows as ρ̂(h/L) ≈ 15/8 h/L: small at h = 1e-3 L.
  double nearNormal = 0.0;
  for (int i = 0; i < n; ++i) {
    double x[3] = {200.0 * (u01(rng) - 0.5), 200.0 * (u01(rng) - 0.5), 0.0};
    x[2] = ff.groundPoint[2] - ((x[0] - ff.groundPoint[0]) * ff.groundNormal[0] +
                                (x[1] - ff.groundPoint[1]) * ff.groundNormal[1]) /
                                   ff.groundNormal[2];
    for (int k = 0; k < 3; ++k)
      x[k] += 1e-3 * L * ff.groundNormal[k];
    double v[3];
    turb(ff, x, v);
    const double vn = v[0] * ff.groundNormal[0] + v[1] * ff.groundNormal[1] + v[2] * ff.groundNormal[2];
    nearNormal = std::max(nearNormal, std::abs(vn) / A);
  }
  // |(∇_p×n)·N| / C is below 3.5 at every point measured (Turbulence.h): 1.875e-3 × 3.5.
  EXPECT_LT(nearNormal, 1.875e-3 * 3.5);
}

TEST(Turbulence, AmplitudeIsTheRMSSpeed) {
  // 40 000 points spread over 400 lattice cells per axis and 400 in time (a new phase each):
  // the RMS of |u_turb| is A to the sampling error (≈ 0.5 %: bound 2 %), for a seed other
  // than the six kTurbulenceCurlRms was measured with; a length scale or more above the
  // ground the ramp is 1 and u_turb is the free-air field bit for bit.
  const double A = 7.5, L = 12.0;
  FlowField free = turbulentField(A, L, false);
  FlowField ground = turbulentField(A, L, true);
  free.turbulenceSeed = ground.turbulenceSeed = 987654321;
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double sum2 = 0.0, comp2[3] = {0.0, 0.0, 0.0};
  const int n = 40000;
  bool sameAbove = true;
  for (int i = 0; i < n; ++i) {
    const double phase = 400.0 * u01(rng);
    free.turbulencePhase = ground.turbulencePhase = phase;
    double x[3] = {400.0 * L * (u01(rng) - 0.5), 400.0 * L * (u01(rng) - 0.5), 0.0};
    // At a height h in [L, 401 L] above the plane (z from the plane's equation).
    const double h = L * (1.0 + 400.0 * u01(rng));
    x[2] = ground.groundPoint[2];
    x[2] += (h - height(ground, x)) / ground.groundNormal[2];
    double v[3], w[3];
    turb(free, x, v);
    turb(ground, x, w);
    for (int k = 0; k < 3; ++k) {
      comp2[k] += v[k] * v[k];
      sameAbove = sameAbove && sameBits(v[k], w[k]);
    }
    sum2 += v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("[ amplitude ] RMS |u| = %.4f for A = %g; components %.4f %.4f %.4f (A/sqrt 3 = "
              "%.4f)\n",
              rms, A, std::sqrt(comp2[0] / n), std::sqrt(comp2[1] / n), std::sqrt(comp2[2] / n),
              A / std::sqrt(3.0));
  EXPECT_NEAR(rms / A, 1.0, 0.02);
  for (int k = 0; k < 3; ++k) // isotropic
    EXPECT_NEAR(std::sqrt(comp2[k] / n) / (A / std::sqrt(3.0)), 1.0, 0.03);
  EXPECT_TRUE(sameAbove);
}

TEST(Turbulence, OffIsThePlainFlowBitForBitAndOnAddsTheCurlNoise) {
  FunnelSettings plain;
  plain.alpha = 80.0;
  FunnelSettings zero = plain; // amplitude 0, every other turbulence key changed
  zero.turbulenceLength = 3.0;
  zero.turbulenceTime = 0.5;
  zero.turbulenceSeed = 99;
  FunnelSettings on = zero;
  on.turbulenceAmplitude = 4.0;
  FlowFieldStorage s1, s2, s3;
  const Filament core = straightCore();
  const FlowField a = makeFlowField(s1, core, coreParams(), plain, profile(), 1.25);
  const FlowField b = makeFlowField(s2, core, coreParams(), zero, profile(), 1.25);
  const FlowField c = makeFlowField(s3, core, coreParams(), on, profile(), 1.25);
  EXPECT_EQ(c.turbulencePhase, 1.25 / 0.5);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int differ = 0;
  for (int i = 0; i < 2000; ++i) {
    const double x = 80.0 * (u01(rng) - 0.5), y = 80.0 * (u01(rng) - 0.5), z = 250.0 * u01(rng);
    const FlowSample pa = flowVelocity(a, x, y, z), pb = flowVelocity(b, x, y, z),
                     pc = flowVelocity(c, x, y, z);
    double u[3];
    turbulenceVelocity(c, x, y, z, u);
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(sameBits(pa.velocity[k], pb.velocity[k])) << i;
      ASSERT_TRUE(sameBits(pc.velocity[k], pa.velocity[k] + u[k])) << i;
      differ += pc.velocity[k] != pa.velocity[k] ? 1 : 0;
    }
    ASSERT_TRUE(sameBits(pa.psi, pc.psi) && sameBits(pa.r, pc.r) && sameBits(pa.z, pc.z));
  }
  EXPECT_GT(differ, 5000);
}

namespace {

Scene turbulentScene(double amplitude) {
  Scene s = defaultScene();
  s.core.segments = 24;
  s.core.circulation = 2.0e4;
  s.time.dt = 2e-3;
  s.time.frameInterval = 0.02;
  s.time.frames = 12;
  s.particles.perStep = 6;
  s.particles.condensationPerStep = 4;
  s.particles.densityResolution = 0;
  s.funnel.turbulenceAmplitude = amplitude;
  s.funnel.turbulenceLength = 6.0;
  s.funnel.turbulenceTime = 0.5;
  s.funnel.turbulenceSeed = 3;
  return s;
}

struct ParticleDump {
  std::vector<std::int64_t> id;
  std::vector<double> x, y, z;
  std::int64_t substeps = 0;
};

ParticleDump runTurbulent(double amplitude, int threads) {
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
  TornadoSimulation sim(turbulentScene(amplitude));
  EXPECT_TRUE(sim.advanceTo(sim.frameCount() - 1));
#ifdef _OPENMP
  omp_set_num_threads(saved);
#endif
  ParticleDump d;
  const ParticleSystem *p = sim.particles();
  for (std::size_t i = 0; i < p->count(); ++i) {
    d.id.push_back(p->id()[i]);
    d.x.push_back(p->x()[i]);
    d.y.push_back(p->y()[i]);
    d.z.push_back(p->z()[i]);
  }
  return d;
}

} // namespace

TEST(Turbulence, ParticlesAreTheSameBitsForOneAndTwoThreads) {
  const ParticleDump one = runTurbulent(6.0, 1), two = runTurbulent(6.0, 2);
  const ParticleDump calm = runTurbulent(0.0, 1);
  ASSERT_GT(one.x.size(), 500u);
  ASSERT_EQ(one.id, two.id);
  int moved = 0;
  for (std::size_t i = 0; i < one.x.size(); ++i) {
    ASSERT_TRUE(sameBits(one.x[i], two.x[i]) && sameBits(one.y[i], two.y[i]) &&
                sameBits(one.z[i], two.z[i]))
        << i;
  }
  // The turbulence moved them (against the same run without it).
  ASSERT_EQ(calm.id.size(), one.id.size());
  for (std::size_t i = 0; i < one.x.size(); ++i)
    moved += calm.x[i] != one.x[i] ? 1 : 0;
  EXPECT_GT(moved, int(one.x.size()) / 2);
}

TEST(Turbulence, BadKeysNameTheKeyAndTheRange) {
  const struct {
    const char *doc, *key, *range;
  } cases[] = {
      {R"({"funnel": {"turbulence_amplitude": -1}})", "\"funnel.turbulence_amplitude\"", "[0, 100]"},
      {R"({"funnel": {"turbulence_amplitude": 150}})", "\"funnel.turbulence_amplitude\"", "[0, 100]"},
      {R"({"funnel": {"turbulence_length": 0}})", "\"funnel.turbulence_length\"", "(0, 10000]"},
      {R"({"funnel": {"turbulence_time": -2}})", "\"funnel.turbulence_time\"", "(0, 1e6]"},
      {R"({"funnel": {"turbulence_seed": -1}})", "\"funnel.turbulence_seed\"", "[0, "},
      {R"({"funnel": {"turbulence_seed": 1.5}})", "\"funnel.turbulence_seed\"", "integer"},
  };
  for (const auto &c : cases) {
    const std::string m = errorOf(c.doc);
    EXPECT_NE(m.find(c.key), std::string::npos) << m;
    EXPECT_NE(m.find(c.range), std::string::npos) << m;
  }
  // The error carries the key (the VTK layer appends the property).
  try {
    (void)parseScene(R"({"funnel": {"turbulence_length": -3}})");
    FAIL() << "no error";
  } catch (const Error &e) {
    EXPECT_EQ(e.key(), "funnel.turbulence_length");
  }
  // Good values parse and reach the settings.
  const Scene s = parseScene(R"({"funnel": {"turbulence_amplitude": 2.5, "turbulence_length": 4,
                                            "turbulence_time": 3, "turbulence_seed": 17}})");
  EXPECT_EQ(s.funnel.turbulenceAmplitude, 2.5);
  EXPECT_EQ(s.funnel.turbulenceLength, 4.0);
  EXPECT_EQ(s.funnel.turbulenceTime, 3.0);
  EXPECT_EQ(s.funnel.turbulenceSeed, 17u);
}

TEST(Turbulence, SubstepsResolveTheLengthScale) {
  // theory.md §4.4: with the turbulence on, ω = |v − u| / min(r, L): a particle moves at most
  // maxTurn · min(r, L) a substep. Closed-form counts, |v − W| = 10 m/s, H = 0.02 s, θ = 0.05.
  FlowSample a{};
  a.velocity[0] = 8.0 + 3.0; // 6-8-10 triangle relative to the wind (3, 0, 0)
  a.velocity[1] = 6.0;
  const double wind[3] = {3.0, 0.0, 0.0};
  a.r = 100.0;
  EXPECT_EQ(rk2SubstepCount(a, wind, 0.02, 0.05, 0), 1);          // 10·0.02/(100·0.05) = 0.04
  EXPECT_EQ(rk2SubstepCount(a, wind, 0.02, 0.05, 0, 0.0), 1);     // length 0: none
  EXPECT_EQ(rk2SubstepCount(a, wind, 0.02, 0.05, 0, 0.5), 8);     // 10·0.02/(0.5·0.05) = 8
  EXPECT_EQ(rk2SubstepCount(a, wind, 0.02, 0.05, 0, 0.3), 14);    // 13.33 → 14
  a.r = 0.2; // near the core, r < L: the swirl's count, whatever L
  EXPECT_EQ(rk2SubstepCount(a, wind, 0.02, 0.05, 0, 0.5), rk2SubstepCount(a, wind, 0.02, 0.05, 0));
  EXPECT_EQ(rk2SubstepCount(a, wind, 0.02, 0.05, 0, 0.5), 20);    // 10·0.02/(0.2·0.05) = 20
  // The snapshot says which length: L with the turbulence on, 0 (none) off.
  FlowField ff = turbulentField(2.0, 7.0, true);
  EXPECT_EQ(turbulenceSubstepLength(ff), 7.0);
  ff.turbulenceAmplitude = 0.0;
  EXPECT_EQ(turbulenceSubstepLength(ff), 0.0);
}
