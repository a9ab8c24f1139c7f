// A terrain series, a height field that moves (theory.md §5.11): heights and normals between
// two frames against the closed-form linear interpolation of the analytic surfaces written
// into the frames, held outside the series' times, the first crossing of a segment, the
// core's base on the moving ground every frame, the image plane, no particle below the
// surface, restarts bit for bit, and bad frames and series files.
#include "Error.h"
#include "Scene/Scene.h"
#include "Terrain/TerrainSeries.h"
#include "TornadoSimulation.h"
#include "CoreTapeReplay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

using namespace tf;

namespace {

/// Frame k's plane z = c0 + c1 x + c2 y (a TIN represents it exactly).
struct PlaneFrame {
  double time, c0, c1, c2;
};

const std::vector<PlaneFrame> kPlanes = {
    {0.0, 0.0, 0.0, 0.0}, {0.08, 0.4, 0.03, 0.01}, {0.2, 0.1, -0.02, 0.03}, {0.25, 0.6, 0.01, -0.02}};

/// The closed form of the series at time t, written out independently of TerrainSeries.cpp:
/// the two frames around t and the weight, or the end frames outside the times.
double closedHeight(const std::vector<PlaneFrame> &f, double x, double y, double t, Vec3 &normal) {
  auto plane = [&](const PlaneFrame &p) { return p.c0 + p.c1 * x + p.c2 * y; };
  auto unit = [&](const PlaneFrame &p) { return glm::normalize(Vec3(-p.c1, -p.c2, 1.0)); };
  if (t <= f.front().time) {
    normal = unit(f.front());
    return plane(f.front());
  }
  if (t >= f.back().time) {
    normal = unit(f.back());
    return plane(f.back());
  }
  std::size_t k = 0;
  while (!(t < f[k + 1].time))
    ++k;
  const double w = (t - f[k].time) / (f[k + 1].time - f[k].time);
  normal = glm::normalize((1.0 - w) * unit(f[k]) + w * unit(f[k + 1]));
  return (1.0 - w) * plane(f[k]) + w * plane(f[k + 1]);
}

std::vector<TerrainFrame> planeFrames(const std::vector<PlaneFrame> &planes, double half,
                                      double spacing) {
  const int n = int(std::lround(2.0 * half / spacing)) + 1;
  const double origin[2] = {-half, -half}, step[2] = {spacing, spacing};
  std::vector<TerrainFrame> frames;
  for (const PlaneFrame &p : planes) {
    std::vector<double> h;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        h.push_back(p.c0 + p.c1 * (-half + i * spacing) + p.c2 * (-half + j * spacing));
    TerrainFrame f;
    f.time = p.time;
    f.samples = TerrainSamples::fromGrid(origin, step, n, n, h);
    frames.push_back(std::move(f));
  }
  return frames;
}

Scene seriesScene() {
  Scene s = defaultScene();
  s.core.segments = 24;
  s.core.circulation = 2.0e4;
  s.core.wind = Vec3(8.0, 3.0, 0.0);
  s.time.dt = 2e-3;
  s.time.frameInterval = 0.02;
  s.time.frames = 16; // to t = 0.3 s: past the last frame (0.25 s), held there
  s.particles.perStep = 40;
  s.particles.emitRadiusFactor = 1.5;
  s.terrain.type = TerrainType::Heightfield;
  s.terrain.file = "given-by-the-test.vti.series";
  return s;
}

std::string tempFile(const std::string &name, const std::string &text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

template <class F> void expectError(F &&f, const std::vector<std::string> &needles,
                                    const std::string &key = "") {
  try {
    f();
    ADD_FAILURE() << "no error; expected one naming " << needles.front();
  } catch (const Error &e) {
    for (const std::string &n : needles)
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " / " << n;
    if (!key.empty()) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  }
}

} // namespace

TEST(TerrainSeries, HeightsAndNormalsAreTheInterpolatedFrames) {
  auto series = std::make_shared<const TerrainSurface>(planeFrames(kPlanes, 200.0, 20.0),
                                                       TerrainOptions{});
  ASSERT_EQ(series->frameCount(), kPlanes.size());
  MovingTerrain ground(series);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-199.0, 199.0), ut(-0.05, 0.3);
  int between = 0;
  for (int i = 0; i < 400; ++i) {
    const double x = u(rng), y = u(rng), t = i < 8 ? kPlanes[std::size_t(i % 4)].time : ut(rng);
    ground.setTime(t);
    Vec3 want;
    const double h = closedHeight(kPlanes, x, y, t, want);
    double z;
    Vec3 n;
    ASSERT_TRUE(ground.heightAt(x, y, z, n));
    EXPECT_NEAR(z, h, 1e-12) << "t = " << t;
    EXPECT_LE(glm::length(n - want), 1e-12) << "t = " << t;
    between += t > 0.0 && t < 0.25;
    // Against the exact normal of the interpolated plane: within w (1 − w) |Δ∇h|² rad
    // (theory.md §5.11; the slopes here are below 0.05).
    if (t > 0.0 && t < 0.25) {
      std::size_t k = 0;
      while (!(t < kPlanes[k + 1].time))
        ++k;
      const PlaneFrame &p0 = kPlanes[k], &p1 = kPlanes[k + 1];
      const double w = (t - p0.time) / (p1.time - p0.time);
      const Vec3 exact = glm::normalize(Vec3(-((1 - w) * p0.c1 + w * p1.c1),
                                             -((1 - w) * p0.c2 + w * p1.c2), 1.0));
      const double dg2 = (p1.c1 - p0.c1) * (p1.c1 - p0.c1) + (p1.c2 - p0.c2) * (p1.c2 - p0.c2);
      const double angle = std::acos(std::min(1.0, glm::dot(n, exact)));
      EXPECT_LE(angle, w * (1.0 - w) * dg2 + 1e-12) << "t = " << t;
    }
    // The flat view (the particles' pass and the Terrain output) gives the same surface.
    double zv, nv[3];
    ASSERT_TRUE(terrainHeightAt(ground.mesh(), x, y, zv, nv));
    EXPECT_NEAR(zv, h, 1e-12);
  }
  EXPECT_GT(between, 200);
  // Outside the xy extent: no surface.
  double z;
  Vec3 n;
  EXPECT_FALSE(ground.heightAt(250.0, 0.0, z, n));
  // The first crossing of a segment against the plane of that time (closed form).
  std::uniform_real_distribution<double> ud(-30.0, 30.0), uz(1.0, 20.0);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    const double t = ut(rng);
    ground.setTime(t);
    const Vec3 a(u(rng) * 0.8, u(rng) * 0.8, 0.0), d(ud(rng), ud(rng), 0.0);
    Vec3 na;
    const double ha = closedHeight(kPlanes, a.x, a.y, t, na);
    const double hb = closedHeight(kPlanes, a.x + d.x, a.y + d.y, t, na);
    const Vec3 pa(a.x, a.y, ha + uz(rng)), pb(a.x + d.x, a.y + d.y, hb - uz(rng));
    // Along the segment the height above the (planar) surface is linear: the root is
    // (za − ha) / ((za − ha) − (zb − hb)).
    const double want = (pa.z - ha) / ((pa.z - ha) - (pb.z - hb));
    GroundHit hit;
    ASSERT_TRUE(ground.intersect(pa, pb, hit));
    EXPECT_NEAR(hit.t, want, 1e-9);
    hits++;
    EXPECT_FALSE(ground.intersect(pb, pa, hit)); // leaving the ground is not a crossing into it
  }
  EXPECT_EQ(hits, 300);
}

TEST(TerrainSeries, AnyFrameShapeInterpolatesAtTheSamples) {
  // A rising, drifting mound (not a plane): at every grid sample the surface is the closed
  // form (1 − w) f_k + w f_{k+1} of the sampled functions, exactly.
  auto mound = [](double x, double y, double t) {
    return (1.0 + 4.0 * t) * std::exp(-((x - 10.0 * t) * (x - 10.0 * t) + y * y) / 400.0);
  };
  const std::vector<double> times = {0.0, 0.5, 1.25};
  const int n = 33;
  const double origin[2] = {-64.0, -64.0}, step[2] = {4.0, 4.0};
  std::vector<TerrainFrame> frames;
  for (double t : times) {
    std::vector<double> h;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        h.push_back(mound(origin[0] + i * step[0], origin[1] + j * step[1], t));
    frames.push_back({t, TerrainSamples::fromGrid(origin, step, n, n, h), ""});
  }
  auto series = std::make_shared<const TerrainSurface>(frames, TerrainOptions{});
  MovingTerrain ground(series);
  for (double t : {0.0, 0.2, 0.5, 0.9, 1.25, 2.0, -1.0}) {
    ground.setTime(t);
    const double tc = std::clamp(t, 0.0, 1.25);
    const std::size_t k = tc < 0.5 ? 0 : 1;
    const double w = tc >= 1.25 ? 1.0 : (tc - times[k]) / (times[k + 1] - times[k]);
    for (int j = 0; j < n; j += 3)
      for (int i = 0; i < n; i += 3) {
        const double x = origin[0] + i * step[0], y = origin[1] + j * step[1];
        const double want = (1.0 - w) * mound(x, y, times[k]) + w * mound(x, y, times[k + 1]);
        double z;
        Vec3 nn;
        ASSERT_TRUE(ground.heightAt(x, y, z, nn));
        EXPECT_NEAR(z, want, 1e-12) << "t = " << t << " at (" << x << ", " << y << ")";
      }
  }
  // The relief over every frame: the highest sample is the last frame's peak (x = 12 m).
  EXPECT_NEAR(series->zMax(), mound(12.0, 0.0, 1.25), 1e-12);
  EXPECT_GT(series->zMax(), 5.9);
}

TEST(TerrainSeriesCore, BaseOnTheMovingGroundNoParticleBelow) {
  auto series = std::make_shared<const TerrainSurface>(planeFrames(kPlanes, 600.0, 25.0),
                                                       TerrainOptions{});
  for (TerrainCollision mode : {TerrainCollision::Remove, TerrainCollision::Slide}) {
    Scene s = seriesScene();
    s.terrain.collision = mode;
    TornadoSimulation sim(s, series);
    ASSERT_TRUE(sim.core().baseAnchored);
    ASSERT_NE(sim.movingTerrain(), nullptr);
    ASSERT_TRUE(sim.groundMoves());
    double zMin = INFINITY, zMax = -INFINITY;
    std::size_t lifted = 0;
    for (int frame = 0; frame < s.time.frames; ++frame) {
      ASSERT_TRUE(sim.advanceTo(frame));
      const double t = sim.time();
      const Vec3 b = sim.core().points.front();
      Vec3 want;
      const double h = closedHeight(kPlanes, b.x, b.y, t, want);
      // The base on the ground at the frame's time (the stated tolerance: 1e-9 m).
      ASSERT_LE(std::abs(b.z - h), 1e-9) << "frame " << frame;
      zMin = std::min(zMin, b.z);
      zMax = std::max(zMax, b.z);
      // The image plane is the surface's tangent plane under the base.
      const GroundPlane &g = sim.dynamics().params().ground;
      EXPECT_LE(glm::length(g.normal - want), 1e-12) << "frame " << frame;
      EXPECT_LE(std::abs(g.point.z - h), 1e-9);
      // The Terrain output's surface (terrainMesh) is the surface at the frame's time.
      double zm, nm[3];
      ASSERT_TRUE(terrainHeightAt(*sim.terrainMesh(), 37.0, -81.0, zm, nm));
      EXPECT_NEAR(zm, closedHeight(kPlanes, 37.0, -81.0, t, want), 1e-12);
      // No particle below the surface at the frame's time (tolerance 1e-9 m).
      const ParticleSystem &p = *sim.particles();
      for (std::size_t i = 0; i < p.count(); ++i) {
        Vec3 np;
        const double hp = closedHeight(kPlanes, p.x()[i], p.y()[i], t, np);
        ASSERT_GE(p.z()[i], hp - 1e-9) << "particle " << p.id()[i] << " below, frame " << frame;
      }
      lifted += p.stats().slid;
    }
    std::printf("%s: the base rode the ground over %.3g m; %zu particles lifted or slid at the "
                "frames' last steps; %zu particles at the end\n",
                mode == TerrainCollision::Remove ? "remove" : "slide", zMax - zMin, lifted,
                sim.particles()->count());
    EXPECT_GT(zMax - zMin, 0.3); // the base did ride the ground
    EXPECT_GT(sim.particles()->count(), 0u);
    EXPECT_GT(lifted, 0u); // the rising ground did meet particles: the test can fail
    // Back in time and forward again: the same base bit for bit.
    const Vec3 last = sim.core().points.front();
    ASSERT_TRUE(sim.advanceTo(3));
    ASSERT_TRUE(sim.advanceTo(s.time.frames - 1));
    EXPECT_EQ(sim.core().points.front(), last);
  }
}

// The core-only run's tape on a terrain series: the replay sets the series' time and the image
// plane under the recorded base again, so the core, the ground and the dust are a fresh run's.
TEST(TerrainSeriesCore, ACoreTapeReplaysTheCoreOnTheMovingGround) {
  auto series = std::make_shared<const TerrainSurface>(planeFrames(kPlanes, 600.0, 25.0),
                                                       TerrainOptions{});
  expectCoreTapeReplay(seriesScene(), series, 10, 6, 15);
}

TEST(TerrainSeriesCore, DebrisNeverBelowTheMovingGround) {
  auto series = std::make_shared<const TerrainSurface>(planeFrames(kPlanes, 600.0, 25.0),
                                                       TerrainOptions{});
  Scene s = seriesScene();
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.debris.count = 100;
  s.time.frames = 10;
  TornadoSimulation sim(s, series);
  ASSERT_NE(sim.debris(), nullptr);
  for (int frame = 0; frame < s.time.frames; ++frame) {
    ASSERT_TRUE(sim.advanceTo(frame));
    for (const Vec3 &x : sim.debris()->positions()) {
      Vec3 n;
      ASSERT_GE(x.z, closedHeight(kPlanes, x.x, x.y, sim.time(), n) - 1e-9) << "frame " << frame;
    }
  }
}

TEST(TerrainSeriesErrors, BadFramesAndSeriesFilesAreNamed) {
  const std::vector<TerrainFrame> good = planeFrames(kPlanes, 100.0, 20.0);
  expectError([] { TerrainSurface s(std::vector<TerrainFrame>{}, TerrainOptions{}, "terrain.file \"x.vti.series\""); },
              {"terrain.file \"x.vti.series\"", "no frames"});
  {
    std::vector<TerrainFrame> f = good;
    f[2].time = f[1].time;
    f[2].name = "c.vti";
    expectError([&] { TerrainSurface s(f, TerrainOptions{}, "terrain.file \"x.vti.series\""); },
                {"terrain.file \"x.vti.series\"", "frame 2 \"c.vti\"", "increase strictly"});
  }
  {
    std::vector<TerrainFrame> f = good;
    f[1] = planeFrames({kPlanes[1]}, 100.0, 10.0)[0];
    expectError([&] { TerrainSurface s(f, TerrainOptions{}); }, {"frame 1", "same grid"});
  }
  {
    TerrainOptions o;
    o.simplifyError = 0.1;
    expectError([&] { TerrainSurface s(good, o); }, {"terrain.simplify_error", "allowed: 0"},
                "terrain.simplify_error");
  }
  {
    Scene s = seriesScene();
    s.solids.source = SolidsSource::House;
    auto series = std::make_shared<const TerrainSurface>(planeFrames(kPlanes, 600.0, 25.0),
                                                         TerrainOptions{});
    expectError([&] { TornadoSimulation sim(s, series); }, {"solids.source", "terrain series"},
                "solids.source");
  }
  // The series file (ParaView's file-series description).
  const std::string what = "terrain.file \"s.vti.series\"";
  expectError([&] { readFileSeries("/nonexistent/s.vti.series", what); },
              {what, "cannot open the series file"});
  expectError([&] { readFileSeries(tempFile("tf_bad.vti.series", "{not json"), what); },
              {what, "not a JSON"});
  expectError([&] {
    readFileSeries(tempFile("tf_empty.vti.series",
                            R"({"file-series-version": "1.0", "files": []})"), what);
  }, {what, "\"files\" list is empty"});
  expectError([&] {
    readFileSeries(tempFile("tf_nofiles.vti.series", R"({"file-series-version": "1.0"})"), what);
  }, {what, "no \"files\" list"});
  expectError([&] {
    readFileSeries(tempFile("tf_version.vti.series", R"({"files": [{"name": "a.vti", "time": 0}]})"),
                   what);
  }, {what, "file-series-version"});
  expectError([&] {
    readFileSeries(tempFile("tf_order.vti.series",
                            R"({"file-series-version": "1.0", "files": [{"name": "a.vti", "time": 0},
                               {"name": "b.vti", "time": 2}, {"name": "c.vti", "time": 1.5}]})"),
                   what);
  }, {what, "entry 2 \"c.vti\"", "not after entry 1 \"b.vti\"", "increase strictly"});
  expectError([&] {
    readFileSeries(tempFile("tf_notime.vti.series",
                            R"({"file-series-version": "1.0", "files": [{"name": "a.vti"}]})"),
                   what);
  }, {what, "entry 0 \"a.vti\"", "no \"time\""});
  {
    // More frames than a series holds (the memory cap, theory.md §5.11).
    std::string many = R"({"file-series-version": "1.0", "files": [)";
    for (std::size_t k = 0; k <= kMaxTerrainFrames; ++k)
      many += std::string(k ? ", " : "") + "{\"name\": \"f.vti\", \"time\": " + std::to_string(k) + "}";
    many += "]}";
    expectError([&] { readFileSeries(tempFile("tf_many.vti.series", many), what); },
                {what, "at most 10000 frames"});
  }
  // Names are relative to the series file's folder.
  const std::string ok = tempFile("tf_ok.vti.series",
                                  R"({"file-series-version": "1.0", "files": [{"name": "a_000.vti", "time": 0},
                                     {"name": "sub/a_001.vti", "time": 0.5}]})");
  const std::vector<FileSeriesEntry> e = readFileSeries(ok, what);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[1].name, "sub/a_001.vti");
  EXPECT_EQ(e[1].path, (std::filesystem::path(ok).parent_path() / "sub/a_001.vti").string());
  EXPECT_EQ(e[1].time, 0.5);
  EXPECT_TRUE(isFileSeries("x/A.VTI.SERIES"));
  EXPECT_FALSE(isFileSeries("dem.vti"));
}
