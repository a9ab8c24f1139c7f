// The ambient wind carries the whole tornado (theory.md §3.3, "Ambient wind"): the keyframed
// wind's blend against its Catmull–Rom formula, the core's motion with it (RK4 of the blend,
// against the closed-form integral), the snapshot's velocity (the windless one plus W), the
// particles in the frame moving with a uniform wind (the windless run, so r − f(z) is kept as
// without wind), and the scene key core.wind in both forms (reader, writer, bad input naming
// the key). The debris carried by the wind is in Bodies/TestDebris.cpp.
#include "Core/AmbientWind.h"
#include "Core/Filament.h"
#include "Error.h"
#include "Funnel/FlowField.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/ProfileKeyframes.h"
#include "Particles/ParticleKernels.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace tf;

namespace {

// Four wind keyframes at uneven times.
std::vector<WindKeyframe> fourWinds() {
  return {{0.0, Vec3(5.0, 0.0, 0.0)},
          {1.0, Vec3(10.0, 4.0, 0.0)},
          {3.0, Vec3(-2.0, 8.0, 1.0)},
          {4.0, Vec3(6.0, -3.0, 0.0)}};
}

// The uniform Catmull–Rom polynomial (theory.md §3.2; paper Eq. 12), written out.
Vec3 catmullRom(const Vec3 &p0, const Vec3 &p1, const Vec3 &p2, const Vec3 &p3, double w) {
  return 0.5 * (2.0 * p1 + (-p0 + p2) * w + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * (w * w) +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * (w * w * w));
}
// Its integral over w in [0, 1].
Vec3 catmullRomIntegral(const Vec3 &p0, const Vec3 &p1, const Vec3 &p2, const Vec3 &p3) {
  return 0.5 * (2.0 * p1 + (-p0 + p2) / 2.0 + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) / 3.0 +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) / 4.0);
}

std::string errorOf(const std::string &doc) {
  try {
    parseScene(doc);
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}

void expectErrorParts(const std::string &doc, const std::vector<std::string> &parts) {
  SCOPED_TRACE("document: " + doc);
  const std::string message = errorOf(doc);
  ASSERT_FALSE(message.empty()) << "accepted";
  for (const std::string &part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "message: " << message
                                                    << "\nexpected to contain: " << part;
}

} // namespace

TEST(AmbientWind, BlendIsCatmullRomHeldAtTheEnds) {
  const std::vector<WindKeyframe> k = fourWinds();
  const Vec3 W0 = k[0].wind, W1 = k[1].wind, W2 = k[2].wind, W3 = k[3].wind;
  const Vec3 constant(1.0, 2.0, 3.0);
  auto near = [](const Vec3 &a, const Vec3 &b) { return glm::length(a - b) <= 1e-12; };
  EXPECT_EQ(ambientWind(constant, {}, 2.0), constant); // no keyframes: the vector
  EXPECT_EQ(ambientWind(constant, {{2.0, W2}}, -5.0), W2); // one keyframe: held
  EXPECT_EQ(ambientWind(constant, {{2.0, W2}}, 9.0), W2);
  EXPECT_EQ(ambientWind(constant, k, -1.0), W0); // before the first
  EXPECT_EQ(ambientWind(constant, k, 4.0), W3);  // at and after the last
  EXPECT_EQ(ambientWind(constant, k, 7.0), W3);
  for (double w : {0.0, 0.1, 0.37, 0.5, 0.9}) {
    // First interval: the missing W_{-1} is W0; interior; last: the missing W_4 is W3.
    EXPECT_TRUE(near(ambientWind(constant, k, 0.0 + w), catmullRom(W0, W0, W1, W2, w))) << w;
    EXPECT_TRUE(near(ambientWind(constant, k, 1.0 + 2.0 * w), catmullRom(W0, W1, W2, W3, w))) << w;
    EXPECT_TRUE(near(ambientWind(constant, k, 3.0 + w), catmullRom(W1, W2, W3, W3, w))) << w;
  }
  for (const WindKeyframe &key : k) { // continuous at every keyframe, from both sides
    EXPECT_LT(glm::length(ambientWind(constant, k, key.time - 1e-9) - key.wind), 1e-7);
    EXPECT_LT(glm::length(ambientWind(constant, k, key.time + 1e-9) - key.wind), 1e-7);
  }
}

TEST(AmbientWind, StaticCoreMovesByTheIntegralOfTheBlend) {
  // A static core moves with the wind alone: x(T) = x(0) + ∫ W dt. The blend is a cubic in t
  // on each keyframe interval and RK4 takes W at t, t + dt/2, t + dt (Simpson's rule, exact
  // for cubics), so with steps that end on the keyframe times the core lands on the closed
  // form ∫ W = Σ Δt_i ∫₀¹ p_i(w) dw plus the held last wind, to round-off.
  const std::vector<WindKeyframe> k = fourWinds();
  FilamentParams p;
  p.selfAdvection = false;
  p.hasGround = false;
  p.wind = Vec3(100.0, 100.0, 100.0); // ignored: there are keyframes
  p.windKeyframes = k;
  Filament f;
  for (int i = 0; i <= 8; ++i)
    f.points.emplace_back(3.0, -1.0, 50.0 * i);
  const std::vector<Vec3> start = f.points;
  FilamentDynamics dynamics(p);
  const double dt = 0.01;
  const int steps = 500; // to t = 5 s
  for (int s = 0; s < steps; ++s)
    dynamics.step(f, dt, s * dt);
  const Vec3 integral = 1.0 * catmullRomIntegral(k[0].wind, k[0].wind, k[1].wind, k[2].wind) +
                        2.0 * catmullRomIntegral(k[0].wind, k[1].wind, k[2].wind, k[3].wind) +
                        1.0 * catmullRomIntegral(k[1].wind, k[2].wind, k[3].wind, k[3].wind) +
                        1.0 * k[3].wind;
  for (std::size_t i = 0; i < f.points.size(); ++i)
    EXPECT_LT(glm::length(f.points[i] - (start[i] + integral)), 1e-9) << "vertex " << i;
  // The core's velocity at time t is the wind then.
  std::vector<Vec3> v;
  dynamics.velocity(f, f.points, v, 2.2);
  EXPECT_LT(glm::length(v[3] - ambientWind(p.wind, k, 2.2)), 1e-12);
}

TEST(AmbientWind, SnapshotVelocityIsTheWindlessOnePlusTheWind) {
  // makeFlowField takes the wind at its time; flowVelocity adds it to the funnel's velocity
  // (both swirl modes, a bent core, random points, the ends included).
  Filament f;
  for (int i = 0; i <= 32; ++i) {
    const double s = i / 32.0;
    f.points.emplace_back(200.0 * s * s, 50.0 * std::sin(3.0 * s), 800.0 * s);
  }
  f.baseAnchored = true;
  FilamentParams still;
  still.circulation = 2.0e4;
  FilamentParams windy = still;
  windy.windKeyframes = fourWinds();
  const ProfileKeyframes profile({{0.0, {Vec2(0.0, 30.0), Vec2(500.0, 80.0)}}});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-300.0, 300.0), h(-50.0, 1000.0);
  for (SwirlMode swirl : {SwirlMode::BiotSavart, SwirlMode::Local}) {
    FunnelSettings funnel;
    funnel.alpha = 200.0;
    funnel.swirl = swirl;
    FlowFieldStorage s0, s1;
    const double t = 1.7;
    const FlowField a = makeFlowField(s0, f, still, funnel, profile, t);
    const FlowField b = makeFlowField(s1, f, windy, funnel, profile, t);
    const Vec3 W = ambientWind(Vec3(0.0), fourWinds(), t);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(b.wind[k], W[k]);
    for (int n = 0; n < 200; ++n) {
      const double x = u(rng), y = u(rng), z = h(rng);
      const FlowSample va = flowVelocity(a, x, y, z), vb = flowVelocity(b, x, y, z);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(vb.velocity[k], va.velocity[k] + W[k], 1e-12 * (1.0 + std::abs(va.velocity[k])));
      EXPECT_EQ(vb.psi, va.psi);
      EXPECT_EQ(vb.r, va.r);
    }
  }
}

TEST(AmbientWind, ParticlesInTheMovingFrameAreTheWindlessOnes) {
  // theory.md §3.3: a straight static core drifting with a uniform wind W. In the frame moving
  // with W (ξ = x − W t) the particles must follow the windless run step for step (the RK2
  // step's midpoint sees the funnel carried on by W dt/2), so r − f(z) = Ψ/α drifts exactly as
  // without wind. The naive midpoint (the snapshot frozen at the step's start, x_m = x + dt/2 v)
  // does not: it is checked to differ, so the test can fail.
  const Vec3 W(12.0, -5.0, 0.0);
  const ProfileKeyframes profile({{0.0, {Vec2(0.0, 30.0), Vec2(300.0, 45.0), Vec2(1000.0, 150.0)}}});
  for (SwirlMode swirl : {SwirlMode::BiotSavart, SwirlMode::Local}) {
    FunnelSettings funnel;
    funnel.alpha = 800.0;
    funnel.swirl = swirl;
    FilamentParams still;
    still.circulation = 2.0e4;
    still.selfAdvection = false;
    FilamentParams windy = still;
    windy.wind = W;
    Filament c0, c1;
    for (int i = 0; i <= 32; ++i)
      c0.points.emplace_back(0.0, 0.0, 1000.0 * i / 32);
    c0.baseAnchored = true;
    c1 = c0;
    FilamentDynamics d0(still), d1(windy);
    // Particles released on r = f(z) and on r = f(z) + 20 m.
    std::vector<double> x0, y0, z0;
    for (double z : {20.0, 150.0, 400.0})
      for (double extra : {0.0, 20.0})
        for (double phi : {0.0, 2.1, 4.4}) {
          const double r = profile.radius(0.0, z) + extra;
          x0.push_back(r * std::cos(phi));
          y0.push_back(r * std::sin(phi));
          z0.push_back(z);
        }
    const std::size_t n = x0.size();
    std::vector<double> x1 = x0, y1 = y0, z1 = z0, xn = x0, yn = y0, zn = z0;
    std::vector<double> start(n), drift0(n), drift1(n), driftNaive(n);
    const ParticleFlowKernels kernels = funnelFlowKernels();
    const ParticleExecution exec;
    const double dt = 0.01;
    const int steps = 200;
    FlowFieldStorage s0, s1;
    for (int step = 0; step < steps; ++step) {
      const double t = step * dt;
      const FlowField f0 = makeFlowField(s0, c0, still, funnel, profile, t);
      const FlowField f1 = makeFlowField(s1, c1, windy, funnel, profile, t);
      if (step == 0)
        for (std::size_t i = 0; i < n; ++i)
          start[i] = flowVelocity(f0, x0[i], y0[i], z0[i]).psi / funnel.alpha;
      kernels.advect(f0, dt, x0.data(), y0.data(), z0.data(), n, exec);
      kernels.advect(f1, dt, x1.data(), y1.data(), z1.data(), n, exec);
      for (std::size_t i = 0; i < n; ++i) { // the naive midpoint through the windy snapshot
        const FlowSample a = flowVelocity(f1, xn[i], yn[i], zn[i]);
        const FlowSample b = flowVelocity(f1, xn[i] + 0.5 * dt * a.velocity[0],
                                          yn[i] + 0.5 * dt * a.velocity[1],
                                          zn[i] + 0.5 * dt * a.velocity[2]);
        xn[i] += dt * b.velocity[0];
        yn[i] += dt * b.velocity[1];
        zn[i] += dt * b.velocity[2];
      }
      d0.step(c0, dt, t);
      d1.step(c1, dt, t);
    }
    const double T = steps * dt;
    for (const Vec3 &q : c0.points) // the windless core stayed, the windy one drifted by W T
      ASSERT_EQ(q.x, 0.0);
    for (std::size_t i = 0; i < c1.points.size(); ++i)
      ASSERT_LT(glm::length(c1.points[i] - (c0.points[i] + W * T)), 1e-9);
    const FlowField f0 = makeFlowField(s0, c0, still, funnel, profile, T);
    const FlowField f1 = makeFlowField(s1, c1, windy, funnel, profile, T);
    double worstFrame = 0.0, worstDrift = 0.0, worstRelative = 0.0, naive = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 moving(x1[i] - W.x * T, y1[i] - W.y * T, z1[i] - W.z * T);
      worstFrame = std::max(worstFrame, glm::length(moving - Vec3(x0[i], y0[i], z0[i])));
      drift0[i] = flowVelocity(f0, x0[i], y0[i], z0[i]).psi / funnel.alpha - start[i];
      drift1[i] = flowVelocity(f1, x1[i], y1[i], z1[i]).psi / funnel.alpha - start[i];
      driftNaive[i] = flowVelocity(f1, xn[i], yn[i], zn[i]).psi / funnel.alpha - start[i];
      worstDrift = std::max(worstDrift, std::abs(drift0[i]));
      worstRelative = std::max(worstRelative, std::abs(drift1[i] - drift0[i]));
      naive = std::max(naive, std::abs(driftNaive[i] - drift0[i]));
    }
    std::printf("[ measured ] %s swirl, %d steps of %.2f s in a wind of %.1f m/s: moving-frame "
                "position vs windless <= %.3g m; r - f(z) drift windless <= %.3g m, with wind "
                "differs by <= %.3g m; naive midpoint differs by %.3g m\n",
                swirl == SwirlMode::BiotSavart ? "biot_savart" : "local", steps, dt,
                glm::length(W), worstFrame, worstDrift, worstRelative, naive);
    EXPECT_LT(worstFrame, 1e-8);
    EXPECT_LT(worstRelative, 1e-8);
    EXPECT_GT(naive, 100.0 * std::max(worstRelative, 1e-10));
  }
}

TEST(AmbientWind, SceneKeyAcceptsBothFormsAndRejectsBadOnes) {
  // The vector form.
  const Scene a = parseScene(R"({"core": {"wind": [3, -1, 0.5]}})");
  EXPECT_EQ(a.core.wind, Vec3(3.0, -1.0, 0.5));
  EXPECT_TRUE(a.core.windKeyframes.empty());
  // The list form: keyframes in order, a missing time is 0.
  const Scene b = parseScene(
      R"({"core": {"wind": [{"wind": [1, 2, 3]}, {"time": 2.5, "wind": [-4, 0, 0]}]}})");
  ASSERT_EQ(b.core.windKeyframes.size(), 2u);
  EXPECT_EQ(b.core.windKeyframes[0].time, 0.0);
  EXPECT_EQ(b.core.windKeyframes[0].wind, Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(b.core.windKeyframes[1].time, 2.5);
  EXPECT_EQ(b.core.windKeyframes[1].wind, Vec3(-4.0, 0.0, 0.0));
  // The writer keeps the form; reading it back gives the same keyframes.
  const std::string written = sceneToJson(b);
  EXPECT_NE(written.find("\"wind\": ["), std::string::npos);
  const Scene c = parseScene(written);
  ASSERT_EQ(c.core.windKeyframes.size(), 2u);
  EXPECT_EQ(c.core.windKeyframes[1].time, 2.5);
  EXPECT_EQ(c.core.windKeyframes[1].wind, Vec3(-4.0, 0.0, 0.0));
  EXPECT_EQ(parseScene(sceneToJson(a)).core.wind, a.core.wind);
  EXPECT_TRUE(parseScene(sceneToJson(a)).core.windKeyframes.empty());
  // Bad ones, each naming the key.
  expectErrorParts(R"({"core": {"wind": {"x": 1}}})",
                   {"\"core.wind\"", "an array of 3 numbers or a list of"});
  expectErrorParts(R"({"core": {"wind": [1, 2]}})", {"\"core.wind\"", "got array of 2"});
  expectErrorParts(R"({"core": {"wind": [{"time": 0}]}})", {"\"core.wind[0].wind\" is required"});
  expectErrorParts(R"({"core": {"wind": [{"time": 0, "wind": [1, 2]}]}})",
                   {"\"core.wind[0].wind\"", "an array of 3 numbers"});
  expectErrorParts(R"({"core": {"wind": [{"time": 0, "wind": [1, 2, 3], "speed": 4}]}})",
                   {"unknown key \"core.wind[0].speed\""});
  expectErrorParts(R"({"core": {"wind": [{"time": 1, "wind": [1, 2, 3]}, {"time": 1, "wind": [0, 0, 0]}]}})",
                   {"\"core.wind[1].time\" = 1", "\"core.wind[0].time\"", "strictly increasing"});
  expectErrorParts(R"({"core": {"wind": [{"time": 0, "wind": [1, 2000, 3]}]}})",
                   {"\"core.wind[0].wind[1]\" = 2000", "[-1000, 1000]"});
  expectErrorParts(R"({"core": {"wind": [{"time": "soon", "wind": [1, 2, 3]}]}})",
                   {"\"core.wind[0].time\""});
}

TEST(AmbientWind, TornadoVelocitysSnapshotTakesTheWindAtItsTime) {
  // Tornado Velocity samples CoreFlowSnapshot: the scene's wind (either form) at the time asked.
  Scene scene = defaultScene();
  scene.core.wind = Vec3(8.0, 3.0, 0.0);
  const CoreFlowSnapshot constant(scene, scene.core.points, 0.5, 3.0);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(constant.flow().wind[k], scene.core.wind[k]);
  scene.core.windKeyframes = fourWinds();
  for (double t : {0.0, 0.4, 2.2, 3.7, 9.0}) {
    const CoreFlowSnapshot keyed(scene, scene.core.points, 0.5, t);
    const Vec3 W = ambientWind(scene.core.wind, fourWinds(), t);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(keyed.flow().wind[k], W[k]) << t;
  }
}
