// Tests of the particles (theory.md §4, §8): the counter-based generator, the step rules
// (counts, cap, ids, domain, seeding), RK2 order, thread/executor independence, memory.
//
// Most tests run the particle loops on small analytic flows (below), instantiated here with
// makeParticleFlowKernels<>, so that every expected value has a closed form; the "Funnel"
// tests run the real flow (funnelFlowKernels(), FunnelFlow.h) through the same system.
#include "CounterRandom.h"
#include "Error.h"
#include "Funnel/FlowField.h"
#include "Funnel/FunnelFlow.h"
#include "GradientNoise.h"
#include "Particles/ParticleKernels.h"
#include "Particles/Particles.h"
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
#include <condition_variable>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

using namespace tf;

namespace {

// ---------------------------------------------------------------------------------------
// Analytic flows. They read their parameters from FlowField members (documented per flow),
// take the core's first vertex c as their centre and report r, z about the vertical line
// through it.

#pragma omp declare target
inline FlowSample axialSample(const FlowField &f, double x, double y, double z, double vx,
                              double vy, double vz) {
  const double dx = x - f.core[0], dy = y - f.core[1];
  FlowSample s;
  s.velocity[0] = vx;
  s.velocity[1] = vy;
  s.velocity[2] = vz;
  s.r = std::sqrt(dx * dx + dy * dy);
  s.z = z - f.core[2];
  s.psi = f.alpha * s.r;
  return s;
}

/// v = 0.
struct StillFlow {
  static FlowSample sample(const FlowField &f, double x, double y, double z) {
    return axialSample(f, x, y, z, 0.0, 0.0, 0.0);
  }
};

/// Solid-body rotation about the vertical line through c: v = Ω ẑ × (x − c),
/// Ω = f.circulation (rad/s).
struct SolidBodyFlow {
  static FlowSample sample(const FlowField &f, double x, double y, double z) {
    const double omega = f.circulation;
    return axialSample(f, x, y, z, -omega * (y - f.core[1]), omega * (x - f.core[0]), 0.0);
  }
};

/// A uniform wind v = (f.circulation, f.alpha, f.delta2).
struct UniformFlow {
  static FlowSample sample(const FlowField &f, double x, double y, double z) {
    return axialSample(f, x, y, z, f.circulation, f.alpha, f.delta2);
  }
};

/// A Rankine-like swirl with updraft and inflow (a stand-in funnel): with r̃² = r² + δ_f²,
/// v_θ = Γ r / (2π r̃²), v_z = α / r̃, v_r = −0.1 α r / r̃².
struct SwirlUpdraftFlow {
  static FlowSample sample(const FlowField &f, double x, double y, double z) {
    const double dx = x - f.core[0], dy = y - f.core[1];
    const double rt2 = dx * dx + dy * dy + f.deltaF2;
    const double vt = f.circulation / (2.0 * kPi * rt2);
    const double vr = -0.1 * f.alpha / rt2;
    return axialSample(f, x, y, z, vr * dx - vt * dy, vr * dy + vt * dx, f.alpha / std::sqrt(rt2));
  }
};
#pragma omp end declare target

// ---------------------------------------------------------------------------------------
// A FlowField with its arrays: a straight core from `base` along `direction` (nv vertices)
// and a linear profile f(s) = f0 + slope·s tabulated on [0, profileLength].

struct TestFlow {
  std::vector<double> core, arc, tangent, radius, slopes;
  FlowField field;

  TestFlow(const Vec3 &base, const Vec3 &direction, double length, int nv, double f0,
           double slope, double profileLength = 0.0) {
    const Vec3 d = glm::normalize(direction);
    for (int i = 0; i < nv; ++i) {
      const double s = length * double(i) / double(nv - 1);
      const Vec3 p = base + s * d;
      core.insert(core.end(), {p.x, p.y, p.z});
      tangent.insert(tangent.end(), {d.x, d.y, d.z});
      arc.push_back(s);
    }
    const int np = 65;
    const double zMax = profileLength > 0.0 ? profileLength : length;
    for (int k = 0; k < np; ++k) {
      radius.push_back(f0 + slope * zMax * double(k) / double(np - 1));
      slopes.push_back(slope);
    }
    field.nProfile = np;
    field.zMin = 0.0;
    field.dz = zMax / double(np - 1);
    field.swirl = kSwirlLocal;
    field.hasGround = 1;
    point();
  }
  TestFlow(const TestFlow &other)
      : core(other.core), arc(other.arc), tangent(other.tangent), radius(other.radius),
        slopes(other.slopes), field(other.field) {
    point();
  }
  TestFlow &operator=(const TestFlow &) = delete;

  void point() {
    field.nVertices = int(arc.size());
    field.core = core.data();
    field.arcLength = arc.data();
    field.tangent = tangent.data();
    field.profileRadius = radius.data();
    field.profileSlope = slopes.data();
  }
};

/// A vertical core of 100 m at the origin, f = 10 m everywhere.
TestFlow verticalFlow(double circulation = 0.0, double alpha = 0.0) {
  TestFlow f(Vec3(0.0), Vec3(0.0, 0.0, 1.0), 100.0, 11, 10.0, 0.0);
  f.field.circulation = circulation;
  f.field.alpha = alpha;
  f.field.deltaF2 = 1.0;
  return f;
}

ParticleSettings settings(int perStep, int max, double lifetime, EmitMode emit = EmitMode::Base) {
  ParticleSettings s;
  s.perStep = perStep;
  s.max = max;
  s.condensationPerStep = 0; // dust only (the kinds have tests of their own)
  s.condensationMax = 0;
  s.lifetime = lifetime;
  s.seed = 7;
  s.emit = emit;
  s.emitRadiusFactor = 1.0;
  s.device = DeviceMode::Cpu;
  return s;
}

ParticleDomain hugeDomain() {
  ParticleDomain d;
  d.radius = 1e9;
  d.top = 1e9;
  return d;
}

std::size_t closedFormCount(std::size_t k, std::size_t perStep, std::size_t cap, std::size_t J) {
  return std::min(cap, perStep * std::min(k, J));
}

/// The whole state and outputs of a system, for bitwise comparisons.
struct Dump {
  std::vector<double> x, y, z, age, velocity, speed, psi, r, zz;
  std::vector<std::int64_t> id;
  bool operator==(const Dump &o) const {
    auto same = [](const auto &a, const auto &b) {
      return a.size() == b.size() &&
             (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
    };
    return same(x, o.x) && same(y, o.y) && same(z, o.z) && same(age, o.age) &&
           same(id, o.id) && same(velocity, o.velocity) && same(speed, o.speed) &&
           same(psi, o.psi) && same(r, o.r) && same(zz, o.zz);
  }
};

Dump dump(const ParticleSystem &ps, const FlowField &flow) {
  Dump d;
  const std::size_t n = ps.count();
  d.x.assign(ps.x(), ps.x() + n);
  d.y.assign(ps.y(), ps.y() + n);
  d.z.assign(ps.z(), ps.z() + n);
  d.age.assign(ps.age(), ps.age() + n);
  d.id.assign(ps.id(), ps.id() + n);
  d.velocity.resize(3 * n);
  d.speed.resize(n);
  d.psi.resize(n);
  d.r.resize(n);
  d.zz.resize(n);
  ParticleOutput out;
  out.velocity = d.velocity.data();
  out.speed = d.speed.data();
  out.streamFunction = d.psi.data();
  out.r = d.r.data();
  out.z = d.zz.data();
  ps.output(flow, out);
  return d;
}

/// Steps a system with the swirl-updraft flow through removals of every kind.
Dump runSwirl(const ParticleExecution &exec) {
  TestFlow flow = verticalFlow(2000.0, 40.0);
  ParticleSettings s = settings(300, 5000, 0.5);
  s.condensationPerStep = 200; // and condensation, with a cap and a lifetime of its own
  s.condensationMax = 3000;
  s.condensationLifetime = 0.3;
  ParticleSystem ps(s, makeParticleFlowKernels<SwirlUpdraftFlow>());
  ps.setExecution(exec);
  ParticleDomain domain;
  domain.radius = 30.0;
  domain.top = 25.0;
  for (int n = 0; n < 40; ++n)
    ps.step(flow.field, n, 0.02, GroundPlane(), domain);
  return dump(ps, flow.field);
}

} // namespace

// =======================================================================================
// The counter-based generator

TEST(CounterRandom, KnownAnswers) {
  // Random123 kat_vectors, philox4x32_10: counter, key → output.
  struct Kat {
    std::uint32_t ctr[4], key[2], out[4];
  };
  const Kat kats[] = {
      {{0u, 0u, 0u, 0u}, {0u, 0u}, {0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}},
      {{0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu},
       {0xffffffffu, 0xffffffffu},
       {0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}},
      {{0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u},
       {0xa4093822u, 0x299f31d0u},
       {0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}},
  };
  for (const Kat &k : kats) {
    const Philox4x32Block out =
        philox4x32_10(Philox4x32Block{{k.ctr[0], k.ctr[1], k.ctr[2], k.ctr[3]}}, k.key[0],
                      k.key[1]);
    for (int w = 0; w < 4; ++w)
      EXPECT_EQ(out.v[w], k.out[w]) << "word " << w;
  }
}

TEST(CounterRandom, KeyLayoutAndRange) {
  // (seed, step, index, stream) → counter (index, stream, step_lo, step_hi), key (seed_lo, seed_hi).
  const std::uint64_t seed = 0x0123456789abcdefull, step = 0xfedcba9876543210ull;
  const Philox4x32Block a = counterRandomBlock(seed, step, 17u, 3u);
  const Philox4x32Block b = philox4x32_10(
      Philox4x32Block{{17u, 3u, 0x76543210u, 0xfedcba98u}}, 0x89abcdefu, 0x01234567u);
  for (int w = 0; w < 4; ++w)
    EXPECT_EQ(a.v[w], b.v[w]);
  double u[2];
  counterUniform2(seed, step, 17u, 3u, u);
  EXPECT_EQ(u[0], uniformFromBits(a.v[0], a.v[1]));
  EXPECT_EQ(u[1], uniformFromBits(a.v[2], a.v[3]));
  EXPECT_EQ(uniformFromBits(0u, 0u), 0.0);
  EXPECT_LT(uniformFromBits(0xffffffffu, 0xffffffffu), 1.0);
  EXPECT_EQ(uniformFromBits(0xffffffffu, 0xffffffffu), 1.0 - std::ldexp(1.0, -53));
}

TEST(CounterRandom, ChiSquareUniform) {
  // 2^20 draws over 100 bins; χ² has 99 degrees of freedom (mean 99, σ = √198 ≈ 14.1):
  // accept below 99 + 6σ = 183.4 (a false alarm has probability < 1e-7). The draws vary the
  // index, the step and the stream, so each part of the key is exercised.
  const int bins = 100;
  const int draws = 1 << 20;
  struct Case {
    const char *name;
    int which;
  };
  for (const Case c : {Case{"index", 0}, Case{"step", 1}, Case{"stream", 2}}) {
    std::vector<double> count(bins, 0.0);
    for (int i = 0; i < draws / 2; ++i) {
      double u[2];
      const std::uint32_t k = std::uint32_t(i);
      counterUniform2(42u, c.which == 1 ? k : 5u, c.which == 0 ? k : 9u, c.which == 2 ? k : 0u, u);
      for (double v : u) {
        ASSERT_GE(v, 0.0);
        ASSERT_LT(v, 1.0);
        count[std::size_t(v * bins)] += 1.0;
      }
    }
    const double expected = double(draws) / bins;
    double chi2 = 0.0;
    for (double n : count)
      chi2 += (n - expected) * (n - expected) / expected;
    EXPECT_LT(chi2, 99.0 + 6.0 * std::sqrt(198.0)) << c.name;
    EXPECT_GT(chi2, 99.0 - 6.0 * std::sqrt(198.0)) << c.name << " (too regular)";
  }
}

TEST(CounterRandom, NeighbouringKeysUncorrelated) {
  // Pearson correlation of u(key) with u(key + 1) for neighbours in each key component, and
  // of the two uniforms of one block: |ρ| < 5/√N (N = 2^18, so |ρ| < 0.0098).
  const int n = 1 << 18;
  auto correlation = [&](auto first, auto second) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    for (int i = 0; i < n; ++i) {
      const double a = first(std::uint32_t(i)), b = second(std::uint32_t(i));
      sa += a;
      sb += b;
      saa += a * a;
      sbb += b * b;
      sab += a * b;
    }
    const double ma = sa / n, mb = sb / n;
    return (sab / n - ma * mb) / std::sqrt((saa / n - ma * ma) * (sbb / n - mb * mb));
  };
  auto u0 = [](std::uint64_t seed, std::uint64_t step, std::uint32_t index, std::uint32_t stream) {
    double u[2];
    counterUniform2(seed, step, index, stream, u);
    return u[0];
  };
  const double limit = 5.0 / std::sqrt(double(n));
  EXPECT_LT(std::abs(correlation([&](std::uint32_t i) { return u0(1, 3, i, 0); },
                                 [&](std::uint32_t i) { return u0(1, 3, i + 1, 0); })),
            limit)
      << "index";
  EXPECT_LT(std::abs(correlation([&](std::uint32_t i) { return u0(1, i, 3, 0); },
                                 [&](std::uint32_t i) { return u0(1, i + 1u, 3, 0); })),
            limit)
      << "step";
  EXPECT_LT(std::abs(correlation([&](std::uint32_t i) { return u0(1, 3, i, 0); },
                                 [&](std::uint32_t i) { return u0(1, 3, i, 1); })),
            limit)
      << "stream";
  EXPECT_LT(std::abs(correlation([&](std::uint32_t i) { return u0(i, 3, 5, 0); },
                                 [&](std::uint32_t i) { return u0(i + 1u, 3, 5, 0); })),
            limit)
      << "seed";
  EXPECT_LT(std::abs(correlation(
                [&](std::uint32_t i) {
                  double u[2];
                  counterUniform2(1, 3, i, 0, u);
                  return u[0];
                },
                [&](std::uint32_t i) {
                  double u[2];
                  counterUniform2(1, 3, i, 0, u);
                  return u[1];
                })),
            limit)
      << "the two uniforms of a block";
}

TEST(CounterRandom, BitwiseReproducible) {
  // The same key gives the same bits, whatever thread draws it and in whatever order; and a
  // pinned value guards the key layout against accidental change.
  const int n = 10000;
  std::vector<double> forward(2 * n), threaded(2 * n);
  for (int i = 0; i < n; ++i)
    counterUniform2(99u, 12345u, std::uint32_t(i), 1u, &forward[2 * std::size_t(i)]);
#pragma omp parallel for schedule(dynamic, 7) num_threads(2)
  for (int i = n - 1; i >= 0; --i)
    counterUniform2(99u, 12345u, std::uint32_t(i), 1u, &threaded[2 * std::size_t(i)]);
  EXPECT_EQ(0, std::memcmp(forward.data(), threaded.data(), forward.size() * sizeof(double)));
  const Philox4x32Block b = counterRandomBlock(0u, 0u, 0u, 0u);
  EXPECT_EQ(b.v[0], 0x6627e8d5u); // the all-zero key is Random123's first vector
}

// =======================================================================================
// Counts: per_step, lifetime and cap

TEST(Particles, CountsFollowPerStepAndLifetime) {
  // dt = 0.25, lifetime = 2: J = 8 steps of life, count_k = 7 · min(k, 8); ages are
  // multiples of dt up to the lifetime.
  TestFlow flow = verticalFlow();
  ParticleSystem ps(settings(7, 100000, 2.0), makeParticleFlowKernels<StillFlow>());
  for (std::size_t k = 1; k <= 20; ++k) {
    ps.step(flow.field, std::int64_t(k - 1), 0.25, GroundPlane(), hugeDomain());
    ASSERT_EQ(ps.count(), closedFormCount(k, 7, 100000, 8)) << "after step " << k;
    EXPECT_EQ(ps.stats().seeded, 7u);
    EXPECT_EQ(ps.stats().expired, k > 8 ? 7u : 0u);
    EXPECT_EQ(ps.age()[ps.count() - 1], 0.25);
    EXPECT_EQ(ps.age()[0], 0.25 * double(std::min<std::size_t>(k, 8)));
    for (std::size_t i = 0; i < ps.count(); ++i)
      ASSERT_LE(ps.age()[i], 2.0);
  }
}

TEST(Particles, LifetimeInStepsDespiteRoundOff) {
  // dt = 0.1, lifetime = 0.3: 0.1 + 0.1 + 0.1 > 0.3 in binary, yet a particle lives
  // J = 3 steps; dt = 1e-3, lifetime = 1: J = 1000 after a thousand inexact additions;
  // lifetime 0.35 with dt 0.1: J = 3 (the lifetime ends inside the fourth step).
  struct Case {
    double dt, lifetime;
    std::size_t J;
  };
  for (const Case c : {Case{0.1, 0.3, 3}, Case{1e-3, 1.0, 1000}, Case{0.1, 0.35, 3},
                       Case{0.1, 0.05, 1}}) {
    TestFlow flow = verticalFlow();
    ParticleSystem ps(settings(2, 100000, c.lifetime), makeParticleFlowKernels<StillFlow>());
    const std::size_t steps = c.J + 5;
    for (std::size_t k = 1; k <= steps; ++k) {
      ps.step(flow.field, std::int64_t(k), c.dt, GroundPlane(), hugeDomain());
      ASSERT_EQ(ps.count(), closedFormCount(k, 2, 100000, c.J))
          << "dt " << c.dt << " lifetime " << c.lifetime << " step " << k;
    }
  }
}

TEST(Particles, CapRemovesTheOldest) {
  // per_step 10, cap 35, long lifetime: count = min(35, 10 k); after step k the ids are the
  // 35 newest, consecutive, in emission order (oldest first).
  TestFlow flow = verticalFlow();
  ParticleSystem ps(settings(10, 35, 1e6), makeParticleFlowKernels<StillFlow>());
  for (std::size_t k = 1; k <= 12; ++k) {
    ps.step(flow.field, std::int64_t(k - 1), 0.5, GroundPlane(), hugeDomain());
    ASSERT_EQ(ps.count(), closedFormCount(k, 10, 35, 1000000));
    const std::int64_t newest = std::int64_t(10 * k) - 1;
    const std::int64_t oldest = newest - std::int64_t(ps.count()) + 1;
    for (std::size_t i = 0; i < ps.count(); ++i)
      ASSERT_EQ(ps.id()[i], oldest + std::int64_t(i)) << "step " << k;
    EXPECT_EQ(ps.stats().dropped, k * 10 > 35 ? std::min<std::size_t>(10, 10 * k - 35) : 0u);
    for (std::size_t i = 1; i < ps.count(); ++i)
      ASSERT_GE(ps.age()[i - 1], ps.age()[i]);
  }
}

TEST(Particles, CapAndLifetimeTogether) {
  // per_step 10, lifetime 8 steps, cap 55 → min(55, 10 min(k, 8)); per_step > cap seeds
  // only the cap, the first indices of the step.
  TestFlow flow = verticalFlow();
  ParticleSystem ps(settings(10, 55, 8.0), makeParticleFlowKernels<StillFlow>());
  for (std::size_t k = 1; k <= 30; ++k) {
    ps.step(flow.field, std::int64_t(k), 1.0, GroundPlane(), hugeDomain());
    ASSERT_EQ(ps.count(), closedFormCount(k, 10, 55, 8)) << "step " << k;
  }
  ParticleSystem small(settings(10, 4, 8.0), makeParticleFlowKernels<StillFlow>());
  small.step(flow.field, 3, 1.0, GroundPlane(), hugeDomain());
  small.step(flow.field, 4, 1.0, GroundPlane(), hugeDomain());
  ASSERT_EQ(small.count(), 4u);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(small.id()[i], 40 + i);
  ParticleSystem none(settings(0, 10, 8.0), makeParticleFlowKernels<StillFlow>());
  none.step(flow.field, 0, 1.0, GroundPlane(), hugeDomain());
  EXPECT_EQ(none.count(), 0u);
}

// =======================================================================================
// Ids

TEST(Particles, IdsUniqueAndStable) {
  // In a swirl with removals of every kind, ids are unique, new ids are step · per_step + i,
  // and a particle keeps its id: its state after step n+1 is one RK2 step of its state after
  // step n (bitwise, the kernel applied by hand) and its age grew by dt.
  TestFlow flow = verticalFlow(2000.0, 40.0);
  const ParticleFlowKernels kernels = makeParticleFlowKernels<SwirlUpdraftFlow>();
  ParticleSystem ps(settings(50, 400, 0.3), kernels);
  ParticleDomain domain; // seeds reach r = 10: some start outside; the updraft lifts above 1 m
  domain.radius = 9.5;
  domain.top = 1.0;
  const double dt = 0.02;
  std::set<std::int64_t> everSeen;
  std::vector<double> px, py, pz, page;
  std::vector<std::int64_t> pid;
  std::size_t removedByDomain = 0;
  for (std::int64_t n = 0; n < 60; ++n) {
    ps.step(flow.field, n, dt, GroundPlane(), domain);
    removedByDomain += ps.stats().leftDomain;
    const std::size_t c = ps.count();
    std::set<std::int64_t> ids(ps.id(), ps.id() + c);
    ASSERT_EQ(ids.size(), c) << "duplicate id at step " << n;
    for (std::size_t i = c - 50; i < c; ++i)
      ASSERT_EQ(ps.id()[i], n * 50 + std::int64_t(i - (c - 50)));
    // Survivors of the previous step: advance them by hand and compare.
    std::vector<double> ax = px, ay = py, az = pz;
    kernels.advect(flow.field, dt, ax.data(), ay.data(), az.data(), ax.size(),
                   ParticleExecution());
    std::size_t j = 0, matched = 0;
    for (std::size_t i = 0; i < c; ++i) {
      while (j < pid.size() && pid[j] < ps.id()[i])
        ++j;
      if (j < pid.size() && pid[j] == ps.id()[i]) {
        ASSERT_EQ(ps.x()[i], ax[j]);
        ASSERT_EQ(ps.y()[i], ay[j]);
        ASSERT_EQ(ps.z()[i], az[j]);
        ASSERT_EQ(ps.age()[i], page[j] + dt);
        ++matched;
      } else {
        ASSERT_TRUE(everSeen.count(ps.id()[i]) == 0) << "an id came back";
      }
    }
    if (n > 0) {
      EXPECT_GT(matched, 0u);
    }
    everSeen.insert(ids.begin(), ids.end());
    px.assign(ps.x(), ps.x() + c);
    py.assign(ps.y(), ps.y() + c);
    pz.assign(ps.z(), ps.z() + c);
    page.assign(ps.age(), ps.age() + c);
    pid.assign(ps.id(), ps.id() + c);
  }
  EXPECT_GT(removedByDomain, 0u); // the test did exercise removal by the domain
}

TEST(Particles, StepIndexMustIncrease) {
  TestFlow flow = verticalFlow();
  ParticleSystem ps(settings(3, 100, 10.0), makeParticleFlowKernels<StillFlow>());
  ps.step(flow.field, 5, 0.1, GroundPlane(), hugeDomain());
  EXPECT_THROW(ps.step(flow.field, 5, 0.1, GroundPlane(), hugeDomain()), Error);
  EXPECT_THROW(ps.step(flow.field, 4, 0.1, GroundPlane(), hugeDomain()), Error);
  ps.reset();
  EXPECT_EQ(ps.count(), 0u);
  ps.step(flow.field, 0, 0.1, GroundPlane(), hugeDomain());
  EXPECT_EQ(ps.id()[0], 0);
}

// =======================================================================================
// Removal by the domain

namespace {

/// Steps a system in a uniform wind and checks that each step removes exactly the particles
/// of the previous state that were outside the domain (a closed form per particle).
void checkDomainRemoval(const Vec3 &wind, const ParticleDomain &domain, const char *what) {
  TestFlow flow = verticalFlow();
  flow.field.circulation = wind.x;
  flow.field.alpha = wind.y;
  flow.field.delta2 = wind.z;
  ParticleSystem ps(settings(20, 100000, 1e6), makeParticleFlowKernels<UniformFlow>());
  std::vector<double> px, py, pz;
  std::vector<std::int64_t> pid;
  std::size_t total = 0;
  for (std::int64_t n = 0; n < 40; ++n) {
    ps.step(flow.field, n, 0.5, GroundPlane(), domain);
    std::vector<std::int64_t> expectedIds;
    for (std::size_t i = 0; i < pid.size(); ++i) {
      const double h = pz[i], d2 = px[i] * px[i] + py[i] * py[i];
      if (h >= -domain.groundTolerance && h <= domain.top &&
          d2 <= domain.radius * domain.radius)
        expectedIds.push_back(pid[i]);
    }
    ASSERT_EQ(ps.stats().leftDomain, pid.size() - expectedIds.size()) << what << " step " << n;
    total += ps.stats().leftDomain;
    ASSERT_EQ(ps.count(), expectedIds.size() + 20);
    for (std::size_t i = 0; i < expectedIds.size(); ++i)
      ASSERT_EQ(ps.id()[i], expectedIds[i]);
    px.assign(ps.x(), ps.x() + ps.count());
    py.assign(ps.y(), ps.y() + ps.count());
    pz.assign(ps.z(), ps.z() + ps.count());
    pid.assign(ps.id(), ps.id() + ps.count());
  }
  EXPECT_GT(total, 0u) << what;
}

} // namespace

TEST(Particles, RemovalByDomain) {
  ParticleDomain domain;
  domain.radius = 40.0;
  domain.top = 30.0;
  checkDomainRemoval(Vec3(3.0, 1.0, 0.0), domain, "radius");
  checkDomainRemoval(Vec3(0.0, 0.0, 2.0), domain, "top");
  checkDomainRemoval(Vec3(0.0, 0.0, -1.0), domain, "ground");
  // Within the ground tolerance is on the ground: a wind of −1e-6 m/s for 0.5 s sinks a
  // particle 5e-7 m, kept with a tolerance of 1e-6 m, removed with 1e-7 m.
  domain.groundTolerance = 1e-6;
  checkDomainRemoval(Vec3(1.5, 0.0, -1e-6), domain, "tolerance kept");
  domain.groundTolerance = 1e-7;
  checkDomainRemoval(Vec3(0.0, 0.0, -1e-6), domain, "tolerance removed");
}

TEST(Particles, NonFiniteRemoved) {
  TestFlow flow = verticalFlow();
  flow.field.circulation = std::nan("");
  ParticleSystem ps(settings(5, 100, 100.0), makeParticleFlowKernels<UniformFlow>());
  ps.step(flow.field, 0, 0.1, GroundPlane(), hugeDomain());
  ps.step(flow.field, 1, 0.1, GroundPlane(), hugeDomain());
  EXPECT_EQ(ps.stats().nonFinite, 5u);
  EXPECT_EQ(ps.stats().leftDomain, 5u);
  EXPECT_EQ(ps.count(), 5u);
}

// =======================================================================================
// Seeding

TEST(Particles, BaseSeedsInTheDiskOnTheGround) {
  // A tilted ground and a base off it: seeds lie on the plane, inside the disk of radius
  // k f(0) around the base's foot, uniformly by area (half inside radius R/√2) and angle.
  GroundPlane ground;
  ground.point = Vec3(0.0, 0.0, 1.0);
  ground.normal = glm::normalize(Vec3(0.2, -0.1, 1.0));
  TestFlow flow(Vec3(3.0, 4.0, 7.0), Vec3(0.1, 0.0, 1.0), 200.0, 21, 12.0, 0.05);
  ParticleSettings s = settings(20000, 20000, 10.0);
  s.emitRadiusFactor = 1.5;
  ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
  ps.step(flow.field, 0, 0.1, ground, hugeDomain());
  ASSERT_EQ(ps.count(), 20000u);
  const Vec3 foot = ground.project(Vec3(3.0, 4.0, 7.0));
  const double R = 1.5 * 12.0;
  std::size_t inner = 0, quadrant[4] = {0, 0, 0, 0};
  Vec3 e1 = glm::normalize(glm::cross(ground.normal, Vec3(0.0, 1.0, 0.0)));
  Vec3 e2 = glm::cross(ground.normal, e1);
  for (std::size_t i = 0; i < ps.count(); ++i) {
    const Vec3 p(ps.x()[i], ps.y()[i], ps.z()[i]);
    ASSERT_LE(std::abs(ground.height(p)), 1e-12) << "seed " << i << " off the ground";
    const double d = glm::length(p - foot);
    ASSERT_LT(d, R);
    inner += d * d < 0.5 * R * R;
    const Vec3 q = p - foot;
    quadrant[(glm::dot(q, e1) >= 0 ? 0 : 1) + (glm::dot(q, e2) >= 0 ? 0 : 2)]++;
  }
  // Binomial(20000, 1/2): σ = 70.7; accept within 5σ. Quadrants: p = 1/4, σ = 61.2.
  EXPECT_NEAR(double(inner), 10000.0, 5 * 70.7);
  for (std::size_t q : quadrant)
    EXPECT_NEAR(double(q), 5000.0, 5 * 61.2);
}

TEST(Particles, CoreSeedsInTheTube) {
  // A tilted straight core, f(s) = 10 + 0.1 s: every seed is at arc length s ∈ [0, L] and at
  // distance ρ < k f(s) from the axis; s is uniform in [0, L] (mean L/2) and (ρ / k f(s))²
  // uniform in [0, 1) (mean 1/2), each within 5σ.
  const Vec3 base(5.0, -3.0, 0.0), dir = glm::normalize(Vec3(1.0, 0.5, 3.0));
  const double L = 300.0;
  TestFlow flow(base, dir, L, 31, 10.0, 0.1);
  ParticleSettings s = settings(20000, 20000, 10.0, EmitMode::Core);
  s.emitRadiusFactor = 0.8;
  ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
  ps.step(flow.field, 3, 0.1, GroundPlane(), hugeDomain());
  ASSERT_EQ(ps.count(), 20000u);
  // The angle about the axis is independent of s: each of the 8 cells (s below or above
  // L/2) × (quadrant of the angle) holds n/8 seeds (σ = √(n · 1/8 · 7/8)).
  const Vec3 e1 = glm::normalize(glm::cross(dir, Vec3(1.0, 0.0, 0.0)));
  const Vec3 e2 = glm::cross(dir, e1);
  std::size_t cells[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double sumS = 0.0, sumFrac = 0.0;
  for (std::size_t i = 0; i < ps.count(); ++i) {
    const Vec3 p(ps.x()[i], ps.y()[i], ps.z()[i]);
    const double sp = glm::dot(p - base, dir);
    const Vec3 radial = p - base - sp * dir;
    const double rho = glm::length(radial);
    cells[(sp < L / 2 ? 0 : 4) + (glm::dot(radial, e1) >= 0 ? 0 : 1) +
          (glm::dot(radial, e2) >= 0 ? 0 : 2)]++;
    ASSERT_GE(sp, -1e-9);
    ASSERT_LE(sp, L + 1e-9);
    const double fr = 0.8 * (10.0 + 0.1 * sp);
    ASSERT_LT(rho, fr * (1.0 + 1e-12));
    sumS += sp;
    sumFrac += (rho / fr) * (rho / fr);
  }
  const double n = double(ps.count());
  EXPECT_NEAR(sumS / n, L / 2, 5.0 * L / std::sqrt(12.0 * n));
  EXPECT_NEAR(sumFrac / n, 0.5, 5.0 / std::sqrt(12.0 * n));
  for (std::size_t c : cells)
    EXPECT_NEAR(double(c), n / 8, 5.0 * std::sqrt(n * 7.0 / 64.0));
}

TEST(Particles, CoreSeedsAroundABentCore) {
  // A bent core: measured by the funnel flow's own coordinates (FunnelFlow.h: the closest
  // point on the smooth core curve), every seed has r = ρ < k f(z) with z ∈ [0, L], the
  // arc lengths are uniform (mean L/2), and seeds depend only on (seed, step, index): the
  // same step in a fresh system gives the same seeds.
  TestFlow flow(Vec3(0.0), Vec3(0.0, 0.0, 1.0), 100.0, 5, 6.0, 0.02);
  const double bent[5][3] = {{0, 0, 0}, {10, 0, 25}, {30, 5, 50}, {35, 20, 75}, {30, 40, 100}};
  double s = 0.0;
  for (int i = 0; i < 5; ++i) {
    for (int c = 0; c < 3; ++c)
      flow.core[3 * std::size_t(i) + std::size_t(c)] = bent[i][c];
    if (i > 0) {
      const Vec3 a(bent[i - 1][0], bent[i - 1][1], bent[i - 1][2]);
      const Vec3 b(bent[i][0], bent[i][1], bent[i][2]);
      s += glm::length(b - a);
    }
    flow.arc[std::size_t(i)] = s;
  }
  const double L = s;
  ParticleSettings ps3 = settings(3000, 3000, 10.0, EmitMode::Core);
  ps3.emitRadiusFactor = 0.9;
  ParticleSystem ps(ps3, makeParticleFlowKernels<StillFlow>());
  ps.step(flow.field, 11, 0.1, GroundPlane(), hugeDomain());
  ASSERT_EQ(ps.count(), 3000u);
  double sumZ = 0.0;
  for (std::size_t i = 0; i < ps.count(); ++i) {
    const FlowSample f = flowVelocity(flow.field, ps.x()[i], ps.y()[i], ps.z()[i]);
    ASSERT_GE(f.z, -1e-9);
    ASSERT_LE(f.z, L + 1e-9);
    ASSERT_LT(f.r, 0.9 * (6.0 + 0.02 * f.z) + 1e-9) << "seed " << i;
    sumZ += f.z;
  }
  EXPECT_NEAR(sumZ / 3000.0, L / 2, 5.0 * L / std::sqrt(12.0 * 3000.0));
  ParticleSystem again(ps3, makeParticleFlowKernels<StillFlow>());
  again.step(flow.field, 11, 0.1, GroundPlane(), hugeDomain());
  EXPECT_EQ(0, std::memcmp(ps.x(), again.x(), ps.count() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(ps.y(), again.y(), ps.count() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(ps.z(), again.z(), ps.count() * sizeof(double)));
}

// =======================================================================================
// RK2

namespace {

/// Rotates p about the vertical line through the origin by angle a.
Vec3 rotateZ(const Vec3 &p, double a) {
  return Vec3(std::cos(a) * p.x - std::sin(a) * p.y, std::sin(a) * p.x + std::cos(a) * p.y, p.z);
}

} // namespace

TEST(Particles, RK2IsSecondOrderOnSolidBodyRotation) {
  // Ω = 0.7 rad/s; through the kernel on 8 points, and through the system on particle 0
  // (whose seed is read from a still system), over t = 3 s: the error ratio when dt halves
  // is 4 (within 5 %).
  TestFlow flow = verticalFlow(0.7);
  const ParticleFlowKernels kernels = makeParticleFlowKernels<SolidBodyFlow>();
  const double T = 3.0;
  auto kernelError = [&](int steps) {
    const double dt = T / steps;
    std::vector<double> x, y, z;
    for (int i = 0; i < 8; ++i) {
      x.push_back(5.0 + i);
      y.push_back(-2.0 + 0.5 * i);
      z.push_back(0.25 * i);
    }
    const std::vector<double> x0 = x, y0 = y, z0 = z;
    for (int k = 0; k < steps; ++k)
      kernels.advect(flow.field, dt, x.data(), y.data(), z.data(), x.size(), ParticleExecution());
    double err = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i)
      err = std::max(err, glm::length(Vec3(x[i], y[i], z[i]) -
                                      rotateZ(Vec3(x0[i], y0[i], z0[i]), 0.7 * T)));
    return err;
  };
  const double e1 = kernelError(60), e2 = kernelError(120), e3 = kernelError(240);
  EXPECT_NEAR(e1 / e2, 4.0, 0.2);
  EXPECT_NEAR(e2 / e3, 4.0, 0.2);

  ParticleSystem still(settings(1, 10, 1e6), makeParticleFlowKernels<StillFlow>());
  still.step(flow.field, 0, 1.0, GroundPlane(), hugeDomain());
  const Vec3 seed(still.x()[0], still.y()[0], still.z()[0]);
  ASSERT_GT(glm::length(seed), 1.0);
  auto systemError = [&](int steps) {
    ParticleSystem ps(settings(1, 100000, 1e6), kernels);
    for (int n = 0; n < steps; ++n)
      ps.step(flow.field, n, T / steps, GroundPlane(), hugeDomain());
    EXPECT_EQ(ps.id()[0], 0);
    return glm::length(Vec3(ps.x()[0], ps.y()[0], ps.z()[0]) - rotateZ(seed, 0.7 * T));
  };
  const double s1 = systemError(60), s2 = systemError(120);
  EXPECT_NEAR(s1 / s2, 4.0, 0.2);
}

// =======================================================================================
// Threads, executors, storage

TEST(Particles, BitwiseIdenticalForOneAndTwoThreads) {
  // The whole state and every output, after 40 steps with removals and the cap: 1 thread vs
  // 2, set through omp_set_num_threads and through ParticleExecution::threads.
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const Dump one = runSwirl(ParticleExecution());
  omp_set_num_threads(2);
  const Dump two = runSwirl(ParticleExecution());
  omp_set_num_threads(saved);
#else
  const Dump one = runSwirl(ParticleExecution());
  const Dump two = one;
#endif
  ParticleExecution exec;
  exec.threads = 2;
  const Dump twoExplicit = runSwirl(exec);
  ASSERT_GT(one.x.size(), 1000u);
  EXPECT_TRUE(one == two);
  EXPECT_TRUE(one == twoExplicit);
}

TEST(Particles, DeviceExecutorMatchesHost) {
  // ParticleExecutor::Device runs the target loops (their host fallback without a device;
  // the host loops in a build without offload); results equal the host loops bitwise.
  ParticleExecution device;
  device.executor = ParticleExecutor::Device;
  EXPECT_TRUE(runSwirl(ParticleExecution()) == runSwirl(device));
}

TEST(Particles, NoReallocationWhileStepping) {
  TestFlow flow = verticalFlow(2000.0, 40.0);
  ParticleSystem ps(settings(97, 1000, 0.4), makeParticleFlowKernels<SwirlUpdraftFlow>());
  const std::size_t capacity = ps.capacity(), bytes = ps.stateBytes();
  const double *x = ps.x(), *y = ps.y(), *z = ps.z(), *age = ps.age();
  const std::int64_t *id = ps.id();
  ParticleDomain domain;
  domain.radius = 30.0;
  domain.top = 25.0;
  std::size_t most = 0;
  for (int n = 0; n < 100; ++n) {
    ps.step(flow.field, n, 0.01, GroundPlane(), domain);
    most = std::max(most, ps.count());
    ASSERT_EQ(ps.x(), x);
    ASSERT_EQ(ps.y(), y);
    ASSERT_EQ(ps.z(), z);
    ASSERT_EQ(ps.age(), age);
    ASSERT_EQ(ps.id(), id);
    ASSERT_EQ(ps.capacity(), capacity);
    ASSERT_EQ(ps.stateBytes(), bytes);
  }
  EXPECT_EQ(most, 1000u); // the cap was reached
}

TEST(Particles, MemoryPerParticle) {
  // x, y, z, age (4 doubles), id (int64), the persistent hint (int32 segment + float bound).
  static_assert(sizeof(ParticleHint) == 8, "the hint is 8 bytes");
  EXPECT_EQ(ParticleSystem::stateBytesPerParticle(), 48u);
  EXPECT_LE(ParticleSystem::stateBytesPerParticle(), 64u); // theory.md §8.1
  ParticleSystem ps(settings(10, 150000, 30.0), makeParticleFlowKernels<StillFlow>());
  EXPECT_EQ(ps.capacity(), 150000u);
  EXPECT_LE(ps.stateBytes(), 64u * ps.capacity());
  EXPECT_EQ(ps.stateBytes(), ParticleSystem::stateBytesPerParticle() * ps.capacity());
}

TEST(Particles, OutputsAreTheFlowAtThePositions) {
  TestFlow flow = verticalFlow(2000.0, 40.0);
  ParticleSystem ps(settings(20, 200, 5.0), makeParticleFlowKernels<SwirlUpdraftFlow>());
  for (int n = 0; n < 5; ++n)
    ps.step(flow.field, n, 0.01, GroundPlane(), hugeDomain());
  const std::size_t c = ps.count();
  std::vector<double> points(3 * c), velocity(3 * c), speed(c), age(c);
  std::vector<std::int64_t> id(c);
  ParticleOutput out;
  out.points = points.data();
  out.velocity = velocity.data();
  out.speed = speed.data();
  out.id = id.data();
  out.age = age.data();
  ps.output(flow.field, out); // psi, r, z not requested: skipped
  for (std::size_t i = 0; i < c; ++i) {
    const FlowSample s = SwirlUpdraftFlow::sample(flow.field, ps.x()[i], ps.y()[i], ps.z()[i]);
    ASSERT_EQ(points[3 * i], ps.x()[i]);
    ASSERT_EQ(points[3 * i + 2], ps.z()[i]);
    ASSERT_EQ(velocity[3 * i + 1], s.velocity[1]);
    ASSERT_DOUBLE_EQ(speed[i], glm::length(Vec3(s.velocity[0], s.velocity[1], s.velocity[2])));
    ASSERT_EQ(id[i], ps.id()[i]);
    ASSERT_EQ(age[i], ps.age()[i]);
  }
  const Dump d = dump(ps, flow.field);
  for (std::size_t i = 0; i < c; ++i) {
    const FlowSample s = SwirlUpdraftFlow::sample(flow.field, ps.x()[i], ps.y()[i], ps.z()[i]);
    ASSERT_EQ(d.psi[i], s.psi);
    ASSERT_EQ(d.r[i], s.r);
    ASSERT_EQ(d.zz[i], s.z);
  }
}

// =======================================================================================
// Settings and device selection

// The particles' settings are checked once, by the scene's rules (Scene/SceneKeys.h); the
// ParticleSystem takes what they accept.
TEST(Particles, SettingsValidatedByTheSceneRules) {
  auto message = [](ParticleSettings s) {
    try {
      Scene scene = defaultScene();
      scene.particles = s;
      validateScene(scene);
      ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
    } catch (const Error &e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ParticleSettings s = settings(1, 1, 1.0);
  s.perStep = -1;
  EXPECT_NE(message(s).find("particles.per_step"), std::string::npos);
  s = settings(1, 1, 1.0);
  s.max = -1;
  EXPECT_NE(message(s).find("particles.max"), std::string::npos);
  s = settings(1, 1, 0.0);
  EXPECT_NE(message(s).find("particles.lifetime"), std::string::npos);
  s = settings(1, 1, 1.0);
  s.emitRadiusFactor = 0.0;
  EXPECT_NE(message(s).find("particles.emit_radius_factor"), std::string::npos);
  EXPECT_EQ(message(settings(1, 1, 1.0)), "");
}

TEST(Particles, DeviceSelection) {
  EXPECT_EQ(selectParticleExecutor(DeviceMode::Cpu), ParticleExecutor::Host);
  const bool device = particleOffloadCompiled() && particleOffloadDeviceCount() > 0;
  EXPECT_EQ(selectParticleExecutor(DeviceMode::Auto),
            device ? ParticleExecutor::Device : ParticleExecutor::Host);
  if (device) {
    EXPECT_EQ(selectParticleExecutor(DeviceMode::Gpu), ParticleExecutor::Device);
  } else {
    try {
      selectParticleExecutor(DeviceMode::Gpu);
      ADD_FAILURE() << "gpu without a device must throw";
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find("particles.device"), std::string::npos);
    }
    ParticleSettings s = settings(1, 1, 1.0);
    s.device = DeviceMode::Gpu;
    EXPECT_THROW(ParticleSystem(s, makeParticleFlowKernels<StillFlow>()), Error);
  }
}

// =======================================================================================
// The real funnel flow (FunnelFlow.h) through the system

namespace {

/// A vertical core of 400 m at (10, −20, 0), "local" swirl, cone profile f = 20 + 0.1 z.
TestFlow funnelFlow(double circulation, double alpha) {
  TestFlow f(Vec3(10.0, -20.0, 0.0), Vec3(0.0, 0.0, 1.0), 400.0, 33, 20.0, 0.1);
  f.field.circulation = circulation;
  f.field.alpha = alpha;
  f.field.delta2 = 0.01;
  f.field.deltaF2 = 0.01;
  f.field.swirl = kSwirlLocal;
  return f;
}

} // namespace

TEST(Funnel, SwirlOrbitIsSecondOrder) {
  // α = 0: the local swirl alone moves a particle on a circle about the core at
  // ω = |v| / r (read from the flow at the seed). RK2 through the real flow: the error
  // ratio when dt halves is 4 (within 5 %).
  TestFlow flow = funnelFlow(5000.0, 0.0);
  ParticleSystem still(settings(1, 10, 1e6), makeParticleFlowKernels<StillFlow>());
  still.step(flow.field, 0, 1.0, GroundPlane(), hugeDomain());
  const Vec3 centre(10.0, -20.0, 0.0);
  const Vec3 seed = Vec3(still.x()[0], still.y()[0], still.z()[0]) - centre;
  const FlowSample s0 = flowVelocity(flow.field, still.x()[0], still.y()[0], still.z()[0]);
  const double r0 = std::hypot(seed.x, seed.y);
  ASSERT_GT(r0, 1.0);
  const double sense = seed.x * s0.velocity[1] - seed.y * s0.velocity[0] > 0 ? 1.0 : -1.0;
  const double omega =
      sense * std::hypot(s0.velocity[0], s0.velocity[1]) / r0; // about +z
  const double T = 2.0 * kPi / std::abs(omega) * 0.75; // three quarters of a turn
  auto error = [&](int steps) {
    ParticleSystem ps(settings(1, 100000, 1e6), funnelFlowKernels());
    for (int n = 0; n < steps; ++n)
      ps.step(flow.field, n, T / steps, GroundPlane(), hugeDomain());
    const Vec3 p = Vec3(ps.x()[0], ps.y()[0], ps.z()[0]) - centre;
    return glm::length(p - rotateZ(seed, omega * T));
  };
  const double e1 = error(200), e2 = error(400), e3 = error(800);
  EXPECT_NEAR(e1 / e2, 4.0, 0.2);
  EXPECT_NEAR(e2 / e3, 4.0, 0.2);
}

TEST(Funnel, ParticlesStayOnTheirStreamSurface) {
  // With updraft, the funnel surfaces r = f(z) + c are stream surfaces (theory.md §3): Ψ is
  // constant along a trajectory up to the RK2 error, which falls by ≥ 3× when dt halves.
  // Only particles seeded at r >= 8 m are compared: nearer the axis the swirl turns them by
  // more than a radian per step, outside RK2's asymptotic range.
  auto drift = [](int stepsPerSecond) {
    TestFlow flow = funnelFlow(2000.0, 200.0);
    ParticleSystem ps(settings(20, 100000, 1e6), funnelFlowKernels());
    const double dt = 1.0 / stepsPerSecond;
    ps.step(flow.field, 0, dt, GroundPlane(), hugeDomain());
    std::vector<double> psi0(ps.count()), r0(ps.count());
    ParticleOutput out;
    out.streamFunction = psi0.data();
    out.r = r0.data();
    ps.output(flow.field, out);
    const std::size_t c = ps.count();
    for (int n = 1; n < 2 * stepsPerSecond; ++n)
      ps.step(flow.field, n, dt, GroundPlane(), hugeDomain());
    std::vector<double> psi(ps.count());
    out.streamFunction = psi.data();
    out.r = nullptr;
    ps.output(flow.field, out);
    double worst = 0.0;
    std::size_t compared = 0;
    for (std::size_t i = 0; i < c; ++i) // the first c particles are those of step 0
      if (r0[i] >= 8.0) {
        worst = std::max(worst, std::abs(psi[i] - psi0[i]));
        ++compared;
      }
    EXPECT_GE(compared, 5u);
    return worst;
  };
  const double d1 = drift(50), d2 = drift(100);
  EXPECT_GT(d1, 0.0);
  EXPECT_GT(d1 / d2, 3.0);
}

TEST(Funnel, DefaultKernelsThreadAndExecutorIndependent) {
  // Both swirl modes, through the default kernels: 1 thread, 2 threads and the device
  // executor give the same bits.
  for (const int swirl : {int(kSwirlLocal), int(kSwirlBiotSavart)}) {
    auto run = [swirl](const ParticleExecution &exec) {
      TestFlow flow = funnelFlow(5000.0, 200.0);
      flow.field.swirl = swirl;
      ParticleSystem ps(settings(200, 3000, 0.4), funnelFlowKernels());
      ps.setExecution(exec);
      const ParticleDomain domain = defaultParticleDomain(flow.field, GroundPlane());
      for (int n = 0; n < 30; ++n)
        ps.step(flow.field, n, 0.02, GroundPlane(), domain);
      return dump(ps, flow.field);
    };
    ParticleExecution one, two, device;
    one.threads = 1;
    two.threads = 2;
    device.executor = ParticleExecutor::Device;
    const Dump a = run(one);
    ASSERT_GT(a.x.size(), 1000u);
    EXPECT_TRUE(a == run(two)) << "swirl " << swirl;
    EXPECT_TRUE(a == run(device)) << "swirl " << swirl;
  }
}

// =======================================================================================
// Partitioned over pieces (MPI ranks; Particles.h, Documentation/parallel.md). The pieces run
// in threads here, the global sum a barrier across them: the stand-in for MPI's AllReduce.
namespace {

/// Element-wise sum of `pieces` threads' values, returned to all; counts its calls.
class ThreadSum {
public:
  explicit ThreadSum(int pieces) : pieces_(pieces) {}
  void operator()(std::int64_t *values, int count) {
    std::unique_lock<std::mutex> lock(mutex_);
    const long generation = generation_;
    if (arrived_ == 0)
      sum_.assign(std::size_t(count), 0);
    for (int i = 0; i < count; ++i)
      sum_[std::size_t(i)] += values[i];
    if (++arrived_ == pieces_) {
      result_ = sum_;
      arrived_ = 0;
      ++generation_;
      ++calls_;
      done_.notify_all();
    } else {
      done_.wait(lock, [&] { return generation_ != generation; });
    }
    std::copy(result_.begin(), result_.end(), values);
  }
  long calls() const { return calls_; }

private:
  int pieces_;
  std::mutex mutex_;
  std::condition_variable done_;
  std::vector<std::int64_t> sum_, result_;
  int arrived_ = 0;
  long generation_ = 0, calls_ = 0;
};

struct PieceRun {
  std::vector<ParticleState> states; // after every step
  std::vector<ParticleStepStats> stats;
};

/// Runs `steps` steps of the analytic flow `Flow` (parameters from `flow`) on `pieces` pieces,
/// one thread each.
template <class Flow>
std::vector<PieceRun> runPieces(int pieces, const TestFlow &flow, const ParticleSettings &s,
                                const ParticleDomain &domain, int steps, double dt,
                                long *sums = nullptr, std::size_t reserve = 0,
                                std::vector<std::size_t> *reserved = nullptr,
                                int coreSteps = 0) {
  ThreadSum sum(pieces);
  std::vector<PieceRun> runs{std::size_t(pieces)};
  if (reserved)
    reserved->assign(std::size_t(pieces), 0);
  auto work = [&](int piece) {
    ParticleSystem ps(s, makeParticleFlowKernels<Flow>());
    ParticleExecution exec;
    exec.threads = 1;
    ps.setExecution(exec);
    ParticlePartition partition;
    partition.piece = piece;
    partition.pieces = pieces;
    partition.reserve = reserve;
    if (pieces > 1)
      partition.sum = [&sum](std::int64_t *v, int n) { sum(v, n); };
    ps.setPartition(partition);
    for (int n = 0; n < steps; ++n) {
      if (coreSteps > 0) // steps sized by need, each spanning coreSteps core steps
        ps.stepSubstepped(flow.field, n * coreSteps, dt, coreSteps, GroundPlane(), domain);
      else
        ps.step(flow.field, n, dt, GroundPlane(), domain);
      runs[std::size_t(piece)].states.push_back(ps.saveState());
      runs[std::size_t(piece)].stats.push_back(ps.stats());
    }
    if (reserved)
      (*reserved)[std::size_t(piece)] = ps.reserved();
  };
  std::vector<std::thread> threads;
  for (int p = 0; p < pieces; ++p)
    threads.emplace_back(work, p);
  for (std::thread &t : threads)
    t.join();
  if (sums)
    *sums = sum.calls();
  return runs;
}

/// The union of the pieces' states after step k, in id order (what a run of one piece holds).
ParticleState unionAt(const std::vector<PieceRun> &runs, std::size_t k) {
  std::vector<const ParticleState *> states;
  for (const PieceRun &r : runs)
    states.push_back(&r.states[k]);
  return mergePieceStates(states);
}

bool sameState(const ParticleState &a, const ParticleState &b) {
  auto same = [](const auto &u, const auto &v) {
    return u.size() == v.size() &&
           (u.empty() || std::memcmp(u.data(), v.data(), u.size() * sizeof(u[0])) == 0);
  };
  return same(a.id, b.id) && same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z) &&
         same(a.age, b.age);
}

} // namespace

TEST(ParticlePartition, UnionIsTheSerialSystemBitwise) {
  // Removals of every kind — the domain (a 20 m/s wind carries particles out of a 20 m
  // radius), the cap (301 a step, lifetime 30 steps, cap 4999: binds from step 17 on), the
  // lifetime (0.15 s, 3 steps, in the second case) — with "base" and "core" seeding: after
  // every step the union of 2 and of 3 pieces equals the serial system, particle for particle
  // and bit for bit; every piece holds only its own ids; the pieces' counts of seeded and
  // dropped particles add up to the serial ones.
  TestFlow flow = verticalFlow();
  flow.field.circulation = 20.0; // UniformFlow: v = (20, 3, 0.5) m/s
  flow.field.alpha = 3.0;
  flow.field.delta2 = 0.5;
  ParticleDomain domain;
  domain.radius = 20.0;
  domain.top = 50.0;
  // The third case adds condensation (207 a step in the tube, its own cap 1201 and lifetime
  // 1 s): both kinds' caps bind, each dropping its own oldest.
  for (int c = 0; c < 3; ++c) {
    const EmitMode emit = c == 1 ? EmitMode::Core : EmitMode::Base;
    ParticleSettings s = settings(301, 4999, emit == EmitMode::Base ? 1.5 : 0.15, emit);
    if (c == 2) {
      s.condensationPerStep = 207;
      s.condensationMax = 1201;
      s.condensationLifetime = 1.0;
    }
    const std::vector<PieceRun> serial =
        runPieces<UniformFlow>(1, flow, s, domain, 40, 0.05);
    if (c == 2) { // both caps reached, never passed
      std::size_t most[kParticleKinds] = {0, 0};
      for (const ParticleState &st : serial[0].states) {
        std::size_t n[kParticleKinds] = {0, 0};
        for (std::int64_t id : st.id)
          ++n[int(particleKindOfId(id, s))];
        for (int k = 0; k < kParticleKinds; ++k)
          most[k] = std::max(most[k], n[k]);
      }
      EXPECT_EQ(most[0], 4999u);
      EXPECT_EQ(most[1], 1201u);
    }
    std::size_t dropped = 0, left = 0;
    for (const ParticleStepStats &st : serial[0].stats) {
      dropped += st.dropped;
      left += st.leftDomain;
    }
    if (emit == EmitMode::Base) {
      ASSERT_GT(dropped, 0u); // the cap binds
      ASSERT_GT(left, 0u);    // particles leave the domain
    }
    for (int pieces : {2, 3}) {
      const std::vector<PieceRun> runs =
          runPieces<UniformFlow>(pieces, flow, s, domain, 40, 0.05);
      for (std::size_t k = 0; k < serial[0].states.size(); ++k) {
        ASSERT_TRUE(sameState(unionAt(runs, k), serial[0].states[k]))
            << pieces << " pieces, step " << k;
        std::size_t seeded = 0, drop = 0;
        for (int p = 0; p < pieces; ++p) {
          for (std::int64_t id : runs[std::size_t(p)].states[k].id)
            ASSERT_EQ(id % pieces, p);
          seeded += runs[std::size_t(p)].stats[k].seeded;
          drop += runs[std::size_t(p)].stats[k].dropped;
        }
        EXPECT_EQ(seeded, serial[0].stats[k].seeded);
        EXPECT_EQ(drop, serial[0].stats[k].dropped);
      }
    }
  }
}

TEST(ParticlePartition, BalancedWithinOne) {
  // No particle leaves the domain: the live ids are consecutive (the oldest go first, by
  // lifetime or by the cap), so each of P pieces holds total/P rounded up or down.
  for (int pieces : {2, 3, 4}) {
    const ParticleSettings s = settings(7, 333, 0.3);
    const std::vector<PieceRun> runs =
        runPieces<StillFlow>(pieces, verticalFlow(), s, hugeDomain(), 60, 0.01);
    for (std::size_t k = 0; k < 60; ++k) {
      std::size_t total = 0;
      for (const PieceRun &r : runs)
        total += r.states[k].id.size();
      for (const PieceRun &r : runs) {
        const double share = double(total) / pieces;
        EXPECT_LE(std::abs(double(r.states[k].id.size()) - share), 1.0)
            << pieces << " pieces, step " << k;
      }
    }
  }
}

TEST(ParticlePartition, NoSumBelowTheCap) {
  // A run that never reaches the cap needs no communication; one at the cap, a sum a step
  // (plus a few rounds of the id search when particles must go).
  long sums = -1;
  runPieces<StillFlow>(2, verticalFlow(), settings(5, 1000, 1.0), hugeDomain(), 50, 0.01, &sums);
  EXPECT_EQ(sums, 0);
  runPieces<StillFlow>(2, verticalFlow(), settings(5, 100, 1.0), hugeDomain(), 50, 0.01, &sums);
  EXPECT_GE(sums, 50 - 20); // the cap binds from step 20 on: at least one sum a step
}

TEST(ParticlePartition, SettingsValidated) {
  ParticleSystem ps(settings(5, 100, 1.0), makeParticleFlowKernels<StillFlow>());
  ParticlePartition p;
  p.pieces = 2;
  EXPECT_THROW(ps.setPartition(p), Error); // no sum
  p.sum = [](std::int64_t *, int) {};
  p.piece = 2;
  EXPECT_THROW(ps.setPartition(p), Error); // piece outside [0, pieces)
  p.piece = -1;
  EXPECT_THROW(ps.setPartition(p), Error);
  p.piece = 1;
  p.pieces = 0;
  EXPECT_THROW(ps.setPartition(p), Error);
}

TEST(ParticlePartition, MergeRefusesPiecesThatAreNotOneRun) {
  ParticleState a, b;
  a.lastStep = b.lastStep = 7;
  a.id = {0, 2, 4};
  b.id = {1, 3};
  for (ParticleState *st : {&a, &b})
    for (std::vector<double> *v : {&st->x, &st->y, &st->z, &st->age})
      v->assign(st->id.size(), 0.5);
  const ParticleState whole = mergePieceStates({&b, &a});
  EXPECT_EQ(whole.id, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(whole.lastStep, 7);
  b.lastStep = 8;
  EXPECT_THROW(mergePieceStates({&a, &b}), Error); // two steps
  b.lastStep = 7;
  b.id = {1, 4};
  EXPECT_THROW(mergePieceStates({&a, &b}), Error); // particle 4 twice
}

TEST(ParticlePartition, EachPieceReservesItsShare) {
  // Memory (Documentation/parallel.md): a piece of P reserves ⌈cap/P⌉ + ⌈cap/P⌉/8 + 1024
  // particles (at most the cap), i.e. stateBytesPerParticle() bytes each, not the whole cap.
  EXPECT_EQ(pieceReserve(1000000, 1), 1000000u);
  EXPECT_EQ(pieceReserve(1000000, 2), 500000u + 62500u + 1024u);
  EXPECT_EQ(pieceReserve(1000000, 3), 333334u + 41666u + 1024u);
  EXPECT_EQ(pieceReserve(1000, 4), 1000u); // the margin would pass the cap
  for (int pieces : {1, 2, 4}) {
    ParticleSystem ps(settings(5, 400000, 1.0), makeParticleFlowKernels<StillFlow>());
    ParticlePartition p;
    p.pieces = pieces;
    p.piece = pieces - 1;
    p.sum = [](std::int64_t *, int) {};
    ps.setPartition(p);
    const std::size_t share = (400000 + std::size_t(pieces) - 1) / std::size_t(pieces);
    const std::size_t expected = pieces == 1 ? 400000 : share + share / 8 + 1024;
    EXPECT_EQ(ps.reserved(), expected) << pieces;
    EXPECT_EQ(ps.stateBytes(), expected * ParticleSystem::stateBytesPerParticle()) << pieces;
  }
}

TEST(ParticlePartition, AnOutgrownShareGrowsWithTheSameResults) {
  // A share far too small (50 particles a piece, while each holds up to ~2500): the pieces'
  // arrays grow while they step, and the union is still the serial system bit for bit after
  // every step, through domain, lifetime and cap removals.
  TestFlow flow = verticalFlow();
  flow.field.circulation = 20.0;
  flow.field.alpha = 3.0;
  flow.field.delta2 = 0.5;
  ParticleDomain domain;
  domain.radius = 20.0;
  domain.top = 50.0;
  const ParticleSettings s = settings(301, 4999, 1.5, EmitMode::Base);
  const std::vector<PieceRun> serial = runPieces<UniformFlow>(1, flow, s, domain, 40, 0.05);
  for (int pieces : {2, 3}) {
    std::vector<std::size_t> reserved;
    const std::vector<PieceRun> runs =
        runPieces<UniformFlow>(pieces, flow, s, domain, 40, 0.05, nullptr, 50, &reserved);
    for (std::size_t k = 0; k < serial[0].states.size(); ++k)
      ASSERT_TRUE(sameState(unionAt(runs, k), serial[0].states[k])) << pieces << " pieces, step " << k;
    for (std::size_t r : reserved) { // grown from 50 while stepping, never past the cap
      EXPECT_GT(r, 50u);
      EXPECT_LE(r, 4999u);
    }
  }
}

// =======================================================================================
// Particle steps sized by need (theory.md §4, "Particle steps sized by need";
// ParticleKernels.h rk2SubstepStep, Particles.h stepSubstepped).

TEST(ParticleSubsteps, SolidBodyRotationIsTheClosedFormOfTheSubsteps) {
  // v = Ω ẑ × x: ω = |v| / r = Ω for every particle, so n = ⌈Ω H / θ⌉, and each RK2 midpoint
  // substep of angle φ = Ω H / n is the linear map [[1 − φ²/2, −φ], [φ, 1 − φ²/2]]: after n
  // substeps the particle has turned by n · atan2(φ, 1 − φ²/2) at radius r (1 + φ⁴/4)^(n/2).
  // Hence the angle error n (atan2(φ, 1 − φ²/2) − φ) ≈ n φ³/6 ≤ n θ³/6, and it falls as θ².
  const double omega = 0.7, H = 2.0;
  TestFlow flow = verticalFlow(omega);
  const ParticleFlowKernels kernels = makeParticleFlowKernels<SolidBodyFlow>();
  double previous = 0.0;
  for (const double theta : {0.2, 0.1, 0.05}) {
    std::vector<double> x, y, z;
    for (int i = 0; i < 6; ++i) {
      x.push_back(3.0 + i);
      y.push_back(1.0 - 0.5 * i);
      z.push_back(0.5 * i);
    }
    const std::vector<double> x0 = x, y0 = y, z0 = z;
    const std::int64_t total = kernels.advectSubstepped(
        flow.field, H, theta, 0, x.data(), y.data(), z.data(), nullptr, -1.0, x.size(),
        ParticleExecution(), nullptr, false);
    const int n = int(std::ceil(omega * H / theta));
    EXPECT_EQ(total, std::int64_t(n) * std::int64_t(x.size())) << "theta " << theta;
    const double phi = omega * H / n;
    EXPECT_LE(phi, theta);
    const double turn = n * std::atan2(phi, 1.0 - 0.5 * phi * phi);
    const double grow = std::pow(1.0 + 0.25 * phi * phi * phi * phi, 0.5 * n);
    double angleError = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const Vec3 expected = grow * rotateZ(Vec3(x0[i], y0[i], 0.0), turn);
      EXPECT_NEAR(x[i], expected.x, 1e-9 * (1.0 + std::abs(expected.x)));
      EXPECT_NEAR(y[i], expected.y, 1e-9 * (1.0 + std::abs(expected.y)));
      EXPECT_EQ(z[i], z0[i]);
      const double a = std::atan2(x0[i] * y[i] - y0[i] * x[i], x[i] * x0[i] + y[i] * y0[i]);
      const double exact = std::remainder(omega * H, 2.0 * kPi);
      angleError = std::max(angleError, std::abs(std::remainder(a - exact, 2.0 * kPi)));
    }
    EXPECT_LE(angleError, n * theta * theta * theta / 6.0 * 1.01) << "theta " << theta;
    if (previous > 0.0) {
      EXPECT_NEAR(previous / angleError, 4.0, 0.6) << "theta " << theta; // ∝ θ² (n rounds)
    }
    previous = angleError;
  }
}

TEST(ParticleSubsteps, OrbitOfAStraightCoreWithinTheTurnBound) {
  // The real flow, a straight vertical core, "local" swirl, no updraft (α = 0): a particle
  // circles the axis at ω = |v| / r (its closed form, read at the seed), its stream surface
  // r − f(z) = const being the cylinder r = r₀ (z does not change). One particle step of
  // three quarters of a turn with max_turn θ: n = ⌈ω T / θ⌉ substeps, the angle error within
  // n θ³/6 (the midpoint rule's phase error, as on solid-body rotation, with 10 % for the
  // swirl's variation with r), r within r₀ n θ⁴/8 + 10 %.
  TestFlow flow = funnelFlow(5000.0, 0.0);
  const ParticleFlowKernels kernels = funnelFlowKernels();
  const Vec3 centre(10.0, -20.0, 0.0);
  for (const double r0 : {3.0, 8.0, 15.0}) {
    const Vec3 seed(r0, 0.0, 50.0);
    const Vec3 p0 = centre + seed;
    const FlowSample s0 = flowVelocity(flow.field, p0.x, p0.y, p0.z);
    ASSERT_NEAR(s0.r, r0, 1e-9);
    const double omega = s0.velocity[1] / r0; // v = (0, ω r₀, 0) at (r₀, 0)
    ASSERT_GT(std::abs(omega), 0.0);
    const double T = 1.5 * kPi / std::abs(omega);
    for (const double theta : {0.1, 0.02}) {
      double x = p0.x, y = p0.y, z = p0.z;
      const std::int64_t n = kernels.advectSubstepped(flow.field, T, theta, 0, &x, &y, &z,
                                                      nullptr, -1.0, 1, ParticleExecution(),
                                                      nullptr, false);
      EXPECT_EQ(n, std::int64_t(std::ceil(std::abs(omega) * T / theta)));
      const Vec3 p = Vec3(x, y, z) - centre;
      const double angle = std::atan2(p.y, p.x);
      const double exact = std::remainder(omega * T, 2.0 * kPi);
      EXPECT_LE(std::abs(std::remainder(angle - exact, 2.0 * kPi)),
                1.1 * double(n) * theta * theta * theta / 6.0)
          << "r0 " << r0 << " theta " << theta;
      EXPECT_LE(std::abs(std::hypot(p.x, p.y) - r0),
                1.1 * r0 * double(n) * std::pow(theta, 4) / 8.0 + 1e-9)
          << "r0 " << r0 << " theta " << theta;
      EXPECT_NEAR(p.z, seed.z, 1e-9);
    }
  }
}

TEST(ParticleSubsteps, BitwiseIdenticalForThreadsAndExecutors) {
  // Steps sized by need, through the default kernels, both swirl modes, with and without the
  // core's velocity: 1 thread, 2 threads and the device executor give the same bits, and the
  // substep counts differ from particle to particle (the control is exercised).
  for (const int swirl : {int(kSwirlLocal), int(kSwirlBiotSavart)})
    for (const bool carried : {false, true}) {
      std::int64_t substeps = 0, particles = 0;
      auto run = [&](const ParticleExecution &exec) {
        TestFlow flow = funnelFlow(5000.0, 200.0);
        flow.field.swirl = swirl;
        std::vector<double> carry; // velocity, curved displacement, rotation (theory.md §4.4)
        for (int i = 0; i < flow.field.nVertices; ++i)
          carry.insert(carry.end(), {3.0 + 0.01 * i, -1.0, 0.2, 20.0, -5.0 + 0.1 * i, 1.0, 90.0,
                                     -40.0, 10.0 * i, 0.01, -0.02 + 0.001 * i, 0.03});
        ParticleSettings s = settings(20, 1000, 2.0);
        s.maxTurn = 0.2;
        ParticleSystem ps(s, funnelFlowKernels());
        ps.setExecution(exec);
        const ParticleDomain domain = defaultParticleDomain(flow.field, GroundPlane());
        for (int n = 0; n < 8; ++n) {
          ps.stepSubstepped(flow.field, 4 * n, 0.08, 4, GroundPlane(), domain,
                            carried ? carry.data() : nullptr);
          substeps += ps.lastSubsteps();
          particles += std::int64_t(ps.count());
        }
        return dump(ps, flow.field);
      };
      ParticleExecution one, two, device;
      one.threads = 1;
      two.threads = 2;
      device.executor = ParticleExecutor::Device;
      const Dump a = run(one);
      ASSERT_GT(a.x.size(), 400u);
      EXPECT_GT(substeps, particles) << "no particle took more than one substep";
      EXPECT_TRUE(a == run(two)) << "swirl " << swirl << " carried " << carried;
      EXPECT_TRUE(a == run(device)) << "swirl " << swirl << " carried " << carried;
    }
}

TEST(ParticleSubsteps, PiecesUnionIsTheSerialSystemBitwise) {
  // Steps sized by need over pieces (MPI ranks): each step spans 3 core steps (3 · 101 seeds),
  // the substep count of a particle its own (|v| / r about the axis: from 1 far out to the cap
  // near it); the domain and the cap (1499) remove particles. After every step the union of 2
  // and of 3 pieces equals the serial system bit for bit.
  TestFlow flow = verticalFlow();
  flow.field.circulation = 20.0; // UniformFlow: v = (20, 3, 0.5) m/s
  flow.field.alpha = 3.0;
  flow.field.delta2 = 0.5;
  ParticleDomain domain;
  domain.radius = 20.0;
  domain.top = 50.0;
  ParticleSettings s = settings(101, 1499, 1.5, EmitMode::Base);
  s.maxTurn = 0.3;
  const std::vector<PieceRun> serial =
      runPieces<UniformFlow>(1, flow, s, domain, 20, 0.15, nullptr, 0, nullptr, 3);
  std::size_t dropped = 0;
  for (const ParticleStepStats &st : serial[0].stats)
    dropped += st.dropped;
  ASSERT_GT(dropped, 0u); // the cap binds
  for (int pieces : {2, 3}) {
    const std::vector<PieceRun> runs =
        runPieces<UniformFlow>(pieces, flow, s, domain, 20, 0.15, nullptr, 0, nullptr, 3);
    for (std::size_t k = 0; k < serial[0].states.size(); ++k)
      ASSERT_TRUE(sameState(unionAt(runs, k), serial[0].states[k]))
          << pieces << " pieces, step " << k;
  }
}

// `n` particles seeded in the funnel tube of `scene` at t = 0 (the bench's set-up), of age 0.
ParticleState tubeSeeds(const Scene &scene, int n) {
  TornadoSimulation sim(scene);
  ParticleSettings ps = settings(n, n, 1e9, EmitMode::Core);
  ParticleSystem tube(ps);
  const FlowField &flow = sim.flow();
  tube.step(flow, 0, 1e-6, sim.dynamics().params().ground,
            defaultParticleDomain(flow, sim.dynamics().params().ground));
  ParticleState seeds = tube.saveState();
  seeds.lastStep = -1;
  std::fill(seeds.age.begin(), seeds.age.end(), 0.0);
  return seeds;
}

// `scene` with particle steps of `interval` and `fixed` substeps a step (0: sized by need).
Scene withParticleSteps(Scene scene, double interval, int fixed) {
  scene.particles.stepInterval = interval;
  scene.particles.fixedSubsteps = fixed;
  return scene;
}

// The particles `seeds` after `seconds` of `scene`.
ParticleState endPointsAfter(const Scene &scene, const ParticleState &seeds, double seconds) {
  TornadoSimulation sim(scene);
  sim.setCheckpointPolicy(1, 0);
  sim.particles()->restoreState(seeds);
  sim.advanceTo(int(std::lround(seconds / scene.time.frameInterval)));
  return sim.particles()->saveState();
}

// The 95th percentile of the distances between the particles of `a` and the same particles
// (ids) of `reference`; at least `matched` of them must be in both.
double p95Distance(const ParticleState &a, const ParticleState &reference, std::size_t matched) {
  std::vector<double> d;
  for (std::size_t i = 0, j = 0; i < a.id.size(); ++i) {
    while (j < reference.id.size() && reference.id[j] < a.id[i])
      ++j;
    if (j < reference.id.size() && reference.id[j] == a.id[i])
      d.push_back(glm::length(Vec3(a.x[i], a.y[i], a.z[i]) -
                              Vec3(reference.x[j], reference.y[j], reference.z[j])));
  }
  EXPECT_GE(d.size(), matched);
  std::sort(d.begin(), d.end());
  return d.empty() ? 1e300 : d[std::size_t(std::ceil(0.95 * double(d.size()))) - 1];
}

// The default scene without emission (only seeds), as the accuracy tests below change it.
Scene seedsOnlyDefaultScene() {
  Scene scene = defaultScene();
  scene.particles.perStep = 0;
  scene.particles.condensationPerStep = 0;
  return scene;
}

TEST(ParticleSubsteps, DefaultSceneEndPointsWithinTheBoundOfTheReference) {
  // The default scene (moving, self-advecting core, "local" swirl) with its default particle
  // steps (particles.step_interval, particles.max_turn): 150 particles seeded in the funnel
  // tube at t = 0 (the bench's set-up), their end points after 1 s against the same seeds with
  // the reference (particleReferenceScene: steps of 1/16 ms on a time axis of 1/8 ms): p95
  // within 0.1 m (theory.md §4, the stated accuracy); the old stepping (one RK2 step a core
  // step) is within it too.
  Scene scene = seedsOnlyDefaultScene();
  const ParticleSettings defaults;
  ASSERT_EQ(scene.particles.stepInterval, defaults.stepInterval);
  ASSERT_EQ(scene.particles.maxTurn, defaults.maxTurn);
  const ParticleState seeds = tubeSeeds(scene, 150);
  const ParticleState reference = endPointsAfter(particleReferenceScene(scene), seeds, 1.0);
  const double adaptive = p95Distance(endPointsAfter(scene, seeds, 1.0), reference, 140);
  const double fixed = p95Distance(
      endPointsAfter(withParticleSteps(scene, scene.time.dt, 1), seeds, 1.0), reference, 140);
  EXPECT_LE(adaptive, 0.1);
  EXPECT_LE(fixed, 0.1);
  EXPECT_GT(adaptive, 0.0); // a different run, not the reference itself
}

// The p95 end-point errors after 1 s of 150 tube seeds of `scene` at its own particle steps
// and at steps of 20 ms sized by need, against the reference (particleReferenceScene).
struct OwnAndHalfStepErrors {
  double own, h20;
};
OwnAndHalfStepErrors ownAndHalfStepErrors(const Scene &scene) {
  const ParticleState seeds = tubeSeeds(scene, 150);
  const ParticleState reference = endPointsAfter(particleReferenceScene(scene), seeds, 1.0);
  OwnAndHalfStepErrors e;
  e.own = p95Distance(endPointsAfter(scene, seeds, 1.0), reference, 140);
  e.h20 =
      p95Distance(endPointsAfter(withParticleSteps(scene, 0.02, 0), seeds, 1.0), reference, 140);
  std::printf("p95 error: own steps %.3g m, 20 ms %.3g m\n", e.own, e.h20);
  return e;
}

TEST(ParticleSubsteps, AnUpdraftStretchingTheBaseStaysWithinTheBoundOfTheReference) {
  // The default scene in a wind with an upward part (10 m/s): the core rises while its base
  // stays on the ground, so the lowest segment stretches (and is split once within the second:
  // a step whose core was remeshed, carried to first order), and the smoothing slows the
  // vertex above the base by ~0.6 m/s against its velocity. The carry's cubic takes its end
  // slopes from the rate the core step integrates, the smoothing included (theory.md §4.4);
  // with the velocity alone the particles near the base drift upward by that difference,
  // whatever the step (measured: p95 0.20 m at H = 40 and 20 ms). The default particle steps
  // and H = 20 ms: p95 after 1 s within 0.1 m of the reference, as on the default scene.
  Scene scene = seedsOnlyDefaultScene();
  scene.core.wind = Vec3(8.0, 3.0, 10.0);
  {
    TornadoSimulation sim(scene);
    const std::size_t before = sim.core().points.size();
    sim.advanceTo(25);
    ASSERT_GT(sim.core().points.size(), before) << "the stretched base was not remeshed";
  }
  const OwnAndHalfStepErrors e = ownAndHalfStepErrors(scene);
  EXPECT_LE(e.own, 0.1);
  EXPECT_LE(e.h20, 0.1);
  EXPECT_GT(e.own, 0.0); // a different run, not the reference itself
}

TEST(ParticleSubsteps, TurbulenceInTheGroundFrameStaysWithinTheBoundOfTheReference) {
  // The default scene with curl-noise turbulence of 5 m/s RMS (10 m eddies, theory.md §3.7).
  // Its pattern is fixed in the ground frame; a particle step samples the funnel in the
  // snapshot carried with the core (here ~10 m/s), so the steps add the turbulence at the
  // sample's own position, not the carried one (ParticleKernels.h calmSnapshot). Sampled with
  // the carried snapshot the pattern moved with the core inside every step and jumped back at
  // the next (measured: p95 0.31 m after 1 s at the default steps, 0.16 m at 20 ms; the fixed
  // 1 ms stepping 0.015 m). The default particle steps and H = 20 ms: p95 within 0.1 m of the
  // reference.
  Scene scene = seedsOnlyDefaultScene();
  scene.funnel.turbulenceAmplitude = 5.0;
  const OwnAndHalfStepErrors e = ownAndHalfStepErrors(scene);
  EXPECT_LE(e.own, 0.1);
  EXPECT_LE(e.h20, 0.1);
  EXPECT_GT(e.own, 0.0); // a different run, not the reference itself
}

// The p95 end-point errors after `seconds` of 150 tube seeds of `scene` at particle steps of
// 40 and 20 ms, one RK2 substep each, against the reference (particleReferenceScene).
struct StepErrors {
  double e40, e20;
};
StepErrors stepErrors(const Scene &scene, double seconds) {
  const ParticleState seeds = tubeSeeds(scene, 150);
  const ParticleState reference = endPointsAfter(particleReferenceScene(scene), seeds, seconds);
  StepErrors e;
  e.e40 = p95Distance(endPointsAfter(withParticleSteps(scene, 0.04, 1), seeds, seconds),
                      reference, 140);
  e.e20 = p95Distance(endPointsAfter(withParticleSteps(scene, 0.02, 1), seeds, seconds),
                      reference, 140);
  std::printf("p95 error: H = 40 ms %.3g m, 20 ms %.3g m\n", e.e40, e.e20);
  return e;
}

TEST(ParticleSubsteps, FieldChangingInTimeIsSecondOrderInTheStep) {
  // A funnel whose profile keyframes widen it by half in 1 s, around a still core (no wind, no
  // self-advection: only the field changes in time). Particle steps of H = 40 and 20 ms, one
  // RK2 substep each, against the reference: a step through one snapshot is second order
  // in H only when the snapshot holds the field at the step's middle (theory.md §4.4, "The
  // field over the step"), the error then falling ~4x when H halves; a snapshot of the field
  // at the step's start is first order (~2x, and over 100x larger here).
  Scene scene = seedsOnlyDefaultScene();
  scene.core.selfAdvection = false;
  scene.core.wind = Vec3(0.0);
  ASSERT_EQ(scene.funnel.keyframes.size(), 1u);
  ProfileKeyframe wide = scene.funnel.keyframes[0];
  wide.time = 1.0;
  for (Vec2 &p : wide.profile)
    p.y *= 1.5;
  scene.funnel.keyframes.push_back(wide);
  const StepErrors e = stepErrors(scene, 0.48);
  EXPECT_GT(e.e40, 0.0);
  EXPECT_GT(e.e40 / e.e20, 3.0);
  EXPECT_LE(e.e40, 0.05);
}

TEST(ParticleSubsteps, SuctionVorticesHeldAtTheStepsMiddleAreSecondOrderInTheStep) {
  // The default funnel with four suction vortices orbiting its core at ~50 m/s (theory.md
  // §2.8), particle steps of H = 40 and 20 ms, one RK2 substep each, against the reference
  // (0.24 s):
  // the vortices held in the step's snapshot at the step's middle (theory.md §4.4, "The field
  // over the step") make the step second order in H (error ÷ ~3 when H halves, the rest the
  // substep's own); held at the start, unseen as they move ~2 m over a 40 ms step, the error
  // is first order in H (÷ 2) and 2.5x larger at 40 ms.
  Scene scene = seedsOnlyDefaultScene();
  scene.core.suctionVortices = 4;
  scene.core.suctionCirculationFraction = 0.1;
  scene.core.suctionCoreRadius = 20.0;
  const StepErrors e = stepErrors(scene, 0.24);
  EXPECT_GT(e.e40, 0.0);
  EXPECT_GT(e.e40 / e.e20, 2.7);
  EXPECT_LE(e.e40, 0.06);
}

TEST(ParticleSubsteps, TheReferenceIsAFinerTimeAxisOfTheSameScene) {
  // particleReferenceScene: core steps of time.dt / m no smaller than the rules' smallest
  // (1e-4 s) and about 1/8 ms, whole multiples in a frame; substeps of about 1/16 ms; no
  // emission; valid by the scene rules; the rest of the scene as it was.
  for (double dt : {0.001, 0.002, 0.0005, 0.0004, 0.0001, 0.008}) {
    Scene scene = defaultScene();
    scene.time.dt = dt;
    const Scene ref = particleReferenceScene(scene);
    EXPECT_NO_THROW(validateScene(ref)) << dt;
    const double m = dt / ref.time.dt;
    EXPECT_NEAR(m, std::round(m), 1e-9) << dt;
    EXPECT_GE(ref.time.dt, 1e-4 * (1.0 - 1e-12)) << dt;
    EXPECT_LE(ref.time.dt, std::max(dt, 2.5e-4)) << dt;
    EXPECT_EQ(ref.particles.stepInterval, ref.time.dt);
    const double substep = ref.time.dt / ref.particles.fixedSubsteps;
    EXPECT_GE(substep, 0.5 * 6.25e-5) << dt;
    EXPECT_LE(substep, 1.5 * 6.25e-5) << dt;
    EXPECT_EQ(ref.particles.perStep, 0);
    EXPECT_EQ(ref.particles.condensationPerStep, 0);
    EXPECT_EQ(ref.time.frameInterval, scene.time.frameInterval);
    EXPECT_EQ(ref.core.circulation, scene.core.circulation);
  }
  EXPECT_DOUBLE_EQ(particleReferenceScene(defaultScene()).time.dt, 1.25e-4);
}

// ---------------------------------------------------------------------------------------
// The kinds (theory.md §4.5): dust where "emit" says, condensation in the funnel.

TEST(ParticleKinds, KindIsTheIdLayoutAndCountsAreClosedForm) {
  // 3 dust and 5 condensation a step, no removal: after step k there are 3 (k + 1) dust and
  // 5 (k + 1) condensation particles, and the Kind output of a particle is 0 exactly when its
  // id mod 8 < 3 (ids n · 8 + i, i < 3 dust).
  TestFlow flow = verticalFlow();
  ParticleSettings s = settings(3, 100000, 1e6);
  s.condensationPerStep = 5;
  s.condensationMax = 100000;
  s.condensationLifetime = 1e6;
  ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
  for (int k = 0; k < 12; ++k) {
    ps.step(flow.field, k, 0.01, GroundPlane(), hugeDomain());
    ASSERT_EQ(ps.count(ParticleKind::Dust), std::size_t(3 * (k + 1)));
    ASSERT_EQ(ps.count(ParticleKind::Condensation), std::size_t(5 * (k + 1)));
  }
  std::vector<std::uint8_t> kind(ps.count(), 255);
  ParticleOutput out;
  out.kind = kind.data();
  ps.output(flow.field, out);
  for (std::size_t i = 0; i < ps.count(); ++i) {
    const std::int64_t id = ps.id()[i];
    EXPECT_EQ(int(kind[i]), id % 8 < 3 ? 0 : 1) << "id " << id;
  }
  // Only condensation, only dust: every particle of the one kind.
  for (int dust : {0, 4}) {
    ParticleSettings one = s;
    one.perStep = dust;
    one.condensationPerStep = dust == 0 ? 4 : 0;
    ParticleSystem only(one, makeParticleFlowKernels<StillFlow>());
    only.step(flow.field, 0, 0.01, GroundPlane(), hugeDomain());
    EXPECT_EQ(only.count(dust == 0 ? ParticleKind::Condensation : ParticleKind::Dust), 4u);
    EXPECT_EQ(only.count(), 4u);
  }
}

TEST(ParticleKinds, CondensationSeedsInsideTheFunnel) {
  // A tilted straight core of L = 300 m, f(s) = 10 + 0.1 s; dust at the base, condensation in
  // the funnel: every condensation seed has arc length s ∈ [0, L] along the axis and distance
  // ρ ≤ f(s) from it (k = 1 whatever emit_radius_factor says), its s uniform on [0, L] (mean
  // L/2 within 5σ, i.e. the whole core from the cloud base down to the ground); every dust
  // seed lies on the ground plane z = 0 within k f(0) of the base.
  const Vec3 base(5.0, -3.0, 0.0), dir = glm::normalize(Vec3(1.0, 0.5, 3.0));
  const double L = 300.0;
  TestFlow flow(base, dir, L, 31, 10.0, 0.1);
  ParticleSettings s = settings(2000, 100000, 10.0, EmitMode::Base);
  s.emitRadiusFactor = 2.0;
  s.condensationPerStep = 20000;
  s.condensationMax = 100000;
  ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
  ps.step(flow.field, 2, 0.1, GroundPlane(), hugeDomain());
  ASSERT_EQ(ps.count(ParticleKind::Condensation), 20000u);
  ASSERT_EQ(ps.count(ParticleKind::Dust), 2000u);
  double sumS = 0.0, sumFrac = 0.0;
  for (std::size_t i = 0; i < ps.count(); ++i) {
    const Vec3 p(ps.x()[i], ps.y()[i], ps.z()[i]);
    if (ps.kind(i) == ParticleKind::Dust) {
      ASSERT_NEAR(p.z, 0.0, 1e-12);
      ASSERT_LT(glm::length(p - base), 2.0 * 10.0 * (1.0 + 1e-12));
      continue;
    }
    const double sp = glm::dot(p - base, dir);
    const double rho = glm::length(p - base - sp * dir);
    ASSERT_GE(sp, -1e-9);
    ASSERT_LE(sp, L + 1e-9);
    const double f = 10.0 + 0.1 * sp;
    ASSERT_LE(rho, f * (1.0 + 1e-12)) << "a condensation seed outside the funnel";
    sumS += sp;
    sumFrac += (rho / f) * (rho / f);
  }
  const double n = 20000.0;
  EXPECT_NEAR(sumS / n, L / 2, 5.0 * L / std::sqrt(12.0 * n));
  EXPECT_NEAR(sumFrac / n, 0.5, 5.0 / std::sqrt(12.0 * n)); // uniform in the disk
}

TEST(ParticleKinds, EachKindHasItsOwnCapAndLifetime) {
  // dt = 0.25: dust 7 a step, lifetime 2 s (J = 8 steps), cap 40; condensation 5 a step,
  // lifetime 1 s (J = 4 steps), cap 1000. After step k: dust min(40, 7 min(k, 8)),
  // condensation min(1000, 5 min(k, 4)); the cap drops the oldest dust, so the surviving dust
  // are the newest 40 ids of that kind; no particle is older than its kind's lifetime.
  TestFlow flow = verticalFlow();
  ParticleSettings s = settings(7, 40, 2.0);
  s.condensationPerStep = 5;
  s.condensationMax = 1000;
  s.condensationLifetime = 1.0;
  ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
  for (std::size_t k = 1; k <= 20; ++k) {
    ps.step(flow.field, std::int64_t(k - 1), 0.25, GroundPlane(), hugeDomain());
    ASSERT_EQ(ps.count(ParticleKind::Dust), closedFormCount(k, 7, 40, 8)) << "step " << k;
    ASSERT_EQ(ps.count(ParticleKind::Condensation), closedFormCount(k, 5, 1000, 4))
        << "step " << k;
    std::vector<std::int64_t> dust;
    for (std::size_t i = 0; i < ps.count(); ++i) {
      const double limit = ps.kind(i) == ParticleKind::Dust ? 2.0 : 1.0;
      ASSERT_LE(ps.age()[i], limit * (1.0 + 1e-9));
      if (ps.kind(i) == ParticleKind::Dust)
        dust.push_back(ps.id()[i]);
    }
    // The newest dust ids: those of the last steps, i.e. ids n · 12 + i (i < 7), n ≤ k − 1.
    std::vector<std::int64_t> newest;
    for (std::int64_t n = std::int64_t(k) - 1; n >= 0 && newest.size() < dust.size(); --n)
      for (int i = 6; i >= 0 && newest.size() < dust.size(); --i)
        newest.push_back(n * 12 + i);
    std::sort(newest.begin(), newest.end());
    ASSERT_EQ(dust, newest) << "step " << k;
  }
}

// =======================================================================================
// The fire's scalars (theory.md §4.7): temperature, flame, buoyancy, smoke

namespace {

/// One host thread (the thread count's independence has its own test).
ParticleExecution oneThread() {
  ParticleExecution e;
  e.threads = 1;
  return e;
}

ParticleSettings fireSettings(int flame, int smoke) {
  ParticleSettings s = settings(0, 0, 1.0);
  s.flamePerStep = flame;
  s.flameMax = 100000;
  s.flameLifetime = 1e6;
  s.smokePerStep = smoke;
  s.smokeMax = 100000;
  s.smokeLifetime = 1e6;
  s.fireRadius = 6.0;
  s.fireTemperature = 800.0;
  s.ambientTemperature = 290.0;
  s.coolingTime = 2.0;
  s.flameTime = 0.5;
  s.buoyancy = 0.01;
  s.fireNoiseScale = 1.5;
  s.fireNoiseTime = 0.7;
  return s;
}

/// The fire's outputs of a system, with its state, for bitwise comparisons.
struct FireDump {
  Dump base;
  std::vector<double> temperature, flame;
  std::vector<std::uint8_t> kind;
  std::vector<float> theta0, flame0;
  bool operator==(const FireDump &o) const {
    auto same = [](const auto &a, const auto &b) {
      return a.size() == b.size() &&
             (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
    };
    return base == o.base && same(temperature, o.temperature) && same(flame, o.flame) &&
           same(kind, o.kind) && same(theta0, o.theta0) && same(flame0, o.flame0);
  }
};

FireDump fireDump(const ParticleSystem &ps, const FlowField &flow) {
  FireDump d;
  d.base = dump(ps, flow);
  const std::size_t n = ps.count();
  d.temperature.resize(n);
  d.flame.resize(n);
  d.kind.resize(n);
  ParticleOutput out;
  out.temperature = d.temperature.data();
  out.flame = d.flame.data();
  out.kind = d.kind.data();
  ps.output(flow, out);
  if (ps.theta0()) {
    d.theta0.assign(ps.theta0(), ps.theta0() + n);
    d.flame0.assign(ps.flame0(), ps.flame0() + n);
  }
  return d;
}

/// A fire under the swirl-updraft flow with every kind, caps binding for flame and smoke.
FireDump runFire(const ParticleExecution &exec) {
  TestFlow flow = verticalFlow(2000.0, 40.0);
  ParticleSettings s = fireSettings(250, 150);
  s.perStep = 40;
  s.max = 100000;
  s.lifetime = 0.5;
  s.condensationPerStep = 30;
  s.condensationMax = 100000;
  s.flameMax = 3000;
  s.flameLifetime = 0.3;
  s.smokeMax = 2500;
  ParticleSystem ps(s, makeParticleFlowKernels<SwirlUpdraftFlow>());
  ps.setExecution(exec);
  ParticleDomain domain;
  domain.radius = 30.0;
  domain.top = 25.0;
  for (int n = 0; n < 30; ++n)
    ps.step(flow.field, n, 0.02, GroundPlane(), domain);
  return fireDump(ps, flow.field);
}

} // namespace

TEST(ParticleFire, HotParticleRisesAndCoolsAsTheClosedFormsInStillAir) {
  // Still air: a flame particle stays at its seed (x, y) and rises by its buoyancy alone,
  // z(t) = w0 τ (1 − e^{−t/τ}), w0 = b θ0, while T(t) = T_a + θ0 e^{−t/τ} and F(t) = F0
  // e^{−t/τ_F}; θ0, F0 from the noise at the seed point (on the ground, z = 0) and time 0,
  // computed here from GradientNoise.h and the formula of theory.md §4.7. Two step sizes:
  // the rise is the exact integral over each step, so both meet the closed form.
  TestFlow flow = verticalFlow();
  for (const double dt : {0.02, 0.1}) {
    const ParticleSettings s = fireSettings(16, 0);
    ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
    ps.setExecution(oneThread());
    ASSERT_TRUE(ps.hasFire());
    const int steps = int(std::lround(3.0 / dt));
    std::size_t hot = 0;
    int checked = 0;
    for (int n = 0; n < steps; ++n) {
      ps.step(flow.field, n, dt, GroundPlane(), hugeDomain());
      // The particles of step 0 (ids 0..15) are at the front, in id order.
      std::vector<double> temperature(ps.count()), flame(ps.count());
      ParticleOutput out;
      out.temperature = temperature.data();
      out.flame = flame.data();
      ps.output(flow.field, out);
      for (std::size_t i = 0; i < 16; ++i) {
        ASSERT_EQ(ps.id()[i], std::int64_t(i));
        const double x = ps.x()[i], y = ps.y()[i];
        const double theta0 = double(float(
            s.fireTemperature *
            std::clamp(0.5 + gradientNoise4(s.seed, 16, x / s.fireNoiseScale,
                                            y / s.fireNoiseScale, 0.0, 0.0),
                       0.0, 1.0)));
        const double f0 = double(float(std::clamp(
            0.5 + gradientNoise4(s.seed, 17, x / s.fireNoiseScale, y / s.fireNoiseScale, 0.0, 0.0),
            0.0, 1.0)));
        const double t = double(n + 1) * dt;
        const double decay = std::exp(-t / s.coolingTime);
        const double w0 = s.buoyancy * theta0;
        EXPECT_NEAR(ps.z()[i], w0 * s.coolingTime * (1.0 - decay), 1e-12 * (1.0 + w0))
            << "particle " << i << " t " << t;
        EXPECT_NEAR(temperature[i], s.ambientTemperature + theta0 * decay, 1e-9);
        EXPECT_NEAR(flame[i], f0 * std::exp(-t / s.flameTime), 1e-12);
        EXPECT_LE(std::hypot(x, y), s.fireRadius); // seeded in the burning disk
        if (n == 0 && theta0 > 100.0)
          ++hot;
        ++checked;
      }
    }
    EXPECT_GE(hot, 4u); // the test sees real rises, not zeros
    EXPECT_EQ(checked, 16 * steps);
    // At t = 3 s = 1.5 τ a hot particle has risen 1 − e^{−1.5} = 78 % of its final w0 τ.
  }
}

// The fire's rise moves a particle after its step, so its persistent hint's certificate (a
// lower bound on its distance to the core's segments outside the hint's window, FlowField.h
// ParticleHint) must be lowered by the rise. In still air (no funnel wind) the step leaves
// every flame where it was and records the exact distance; the rise then brings it closer to
// the segments above it: after every step, every certificate must still bound the distance
// from where the particle is now (it did not before the rise lowered it).
TEST(ParticleFire, RisingFlamesKeepTheirHintsCertificatesTrue) {
  TestFlow flow = verticalFlow(); // 100 m, 10 segments of 10 m, no wind
  ParticleSettings s = fireSettings(30, 0);
  s.buoyancy = 0.02;
  ParticleSystem ps(s, funnelFlowKernels());
  const FlowField &f = flow.field;
  std::size_t checked = 0;
  double rose = 0.0;
  for (std::int64_t n = 0; n < 40; ++n) {
    ps.step(f, n, 0.02, GroundPlane(), hugeDomain());
    const ParticleHint *hints = ps.hints();
    ASSERT_NE(hints, nullptr);
    for (std::size_t i = 0; i < ps.count(); ++i) {
      const ParticleHint &h = hints[i];
      if (h.segment < 0 || !(h.far > 0.0f))
        continue;
      const double p[3] = {ps.x()[i], ps.y()[i], ps.z()[i]};
      double least = INFINITY;
      for (int k = 0; k + 1 < f.nVertices; ++k) {
        if (k >= h.segment - kHintHalfWidth && k <= h.segment + kHintHalfWidth)
          continue; // the window
        const double *a = f.core + 3 * k, *b = a + 3;
        double ab2 = 0.0, t = 0.0;
        for (int c = 0; c < 3; ++c) {
          ab2 += (b[c] - a[c]) * (b[c] - a[c]);
          t += (p[c] - a[c]) * (b[c] - a[c]);
        }
        t = std::clamp(t / ab2, 0.0, 1.0);
        double d2 = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double q = a[c] + t * (b[c] - a[c]) - p[c];
          d2 += q * q;
        }
        least = std::min(least, std::sqrt(d2));
      }
      ASSERT_LE(double(h.far), least) << "particle " << ps.id()[i] << " at step " << n;
      ++checked;
      rose = std::max(rose, p[2]);
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(rose, 2.0) << "the flames rose";
}

TEST(ParticleFire, CoolingIsExponentialAndBuoyancyOffLeavesStillParticles) {
  // (T − T_a) halves every τ ln 2, whatever θ0: the ratio of two outputs a time Δ apart is
  // e^{−Δ/τ}. With buoyancy 0 a particle in still air stays where it was seeded.
  TestFlow flow = verticalFlow();
  ParticleSettings s = fireSettings(20, 0);
  s.buoyancy = 0.0;
  s.coolingTime = 0.8;
  ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
  ps.setExecution(oneThread());
  const double dt = 0.02;
  std::vector<double> first;
  for (int n = 0; n < 100; ++n) {
    ps.step(flow.field, n, dt, GroundPlane(), hugeDomain());
    std::vector<double> temperature(ps.count());
    ParticleOutput out;
    out.temperature = temperature.data();
    ps.output(flow.field, out);
    if (n == 9)
      first.assign(temperature.begin(), temperature.begin() + 20);
    if (n == 99)
      for (std::size_t i = 0; i < 20; ++i) {
        EXPECT_EQ(ps.z()[i], 0.0);
        const double a = first[i] - s.ambientTemperature, b = temperature[i] - s.ambientTemperature;
        if (a > 1.0) {
          EXPECT_NEAR(b / a, std::exp(-90.0 * dt / s.coolingTime), 1e-9);
        } else {
          EXPECT_GE(b, 0.0);
        }
      }
  }
}

TEST(ParticleFire, ScalarsInRangeKindsLaidOutAndSmokeWhereItBurns) {
  TestFlow flow = verticalFlow(2000.0, 40.0);
  const FireDump d = runFire(oneThread());
  ParticleSettings s = fireSettings(250, 150);
  ASSERT_GT(d.kind.size(), 4000u);
  std::size_t perKind[kParticleKinds] = {0, 0, 0, 0};
  double lo = 1e9, hi = -1e9;
  for (std::size_t i = 0; i < d.kind.size(); ++i) {
    const int k = d.kind[i];
    ASSERT_LT(k, kParticleKinds);
    ++perKind[k];
    const double T = d.temperature[i], F = d.flame[i];
    if (k == int(ParticleKind::Dust) || k == int(ParticleKind::Condensation)) {
      EXPECT_EQ(T, s.ambientTemperature);
      EXPECT_EQ(F, 0.0);
      EXPECT_EQ(d.theta0[i], 0.0f);
    } else {
      EXPECT_GE(T, s.ambientTemperature);
      EXPECT_LE(T, s.ambientTemperature + s.fireTemperature);
      EXPECT_GE(d.theta0[i], 0.0f);
      EXPECT_LE(d.theta0[i], float(s.fireTemperature));
      lo = std::min(lo, double(d.theta0[i]));
      hi = std::max(hi, double(d.theta0[i]));
      EXPECT_GE(F, 0.0);
      EXPECT_LE(F, 1.0);
      if (k == int(ParticleKind::Smoke)) {
        EXPECT_EQ(F, 0.0);
      }
    }
  }
  EXPECT_GT(perKind[0], 0u);
  EXPECT_GT(perKind[1], 0u);
  EXPECT_LE(perKind[2], 3000u); // the caps
  EXPECT_LE(perKind[3], 2500u);
  EXPECT_EQ(perKind[3], 2500u);
  EXPECT_GT(perKind[2], 1000u);
  EXPECT_GT(hi - lo, 0.5 * s.fireTemperature); // the noise spreads θ0 over its range

  // Smoke is seeded at the strongest flame of four candidates: the flame noise at smoke seeds
  // is, on average, above that at flame seeds (uniform in the disk). Freshly seeded particles
  // in still air: their seed points.
  ParticleSettings still = fireSettings(2000, 2000);
  still.buoyancy = 0.0;
  ParticleSystem ps(still, makeParticleFlowKernels<StillFlow>());
  ps.setExecution(oneThread());
  ps.step(flow.field, 0, 0.01, GroundPlane(), hugeDomain());
  double sum[kParticleKinds] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < ps.count(); ++i)
    sum[int(ps.kind(i))] += gradientNoise4(still.seed, 17, ps.x()[i] / still.fireNoiseScale,
                                           ps.y()[i] / still.fireNoiseScale, 0.0, 0.0);
  EXPECT_GT(sum[3] / 2000.0, sum[2] / 2000.0 + 0.1);
}

TEST(ParticleFire, BitwiseIdenticalForThreadsAndExecutors) {
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const FireDump one = runFire(ParticleExecution());
  omp_set_num_threads(2);
  const FireDump two = runFire(ParticleExecution());
  omp_set_num_threads(saved);
#else
  const FireDump one = runFire(ParticleExecution());
  const FireDump two = one;
#endif
  ParticleExecution device;
  device.executor = ParticleExecutor::Device;
  ASSERT_GT(one.kind.size(), 4096u); // the parallel loops' threshold
  EXPECT_TRUE(one == two);
  EXPECT_TRUE(one == runFire(device));
}

TEST(ParticleFire, PiecesUnionIsTheSerialSystemBitwise) {
  // Two pieces against one, with the flame and smoke caps binding: the union of the pieces,
  // the fire's scalars included, is the serial system after every step.
  TestFlow flow = verticalFlow(2000.0, 40.0);
  ParticleSettings s = fireSettings(37, 23);
  s.perStep = 11;
  s.max = 100000;
  s.flameMax = 400;
  s.smokeMax = 300;
  s.flameLifetime = 0.4;
  ParticleDomain domain;
  domain.radius = 30.0;
  domain.top = 25.0;
  const auto serial = runPieces<SwirlUpdraftFlow>(1, flow, s, domain, 30, 0.02);
  const auto split = runPieces<SwirlUpdraftFlow>(2, flow, s, domain, 30, 0.02);
  for (std::size_t k = 0; k < 30; ++k) {
    struct P {
      std::int64_t id;
      double x, y, z, age;
      float theta0, flame0;
    };
    std::vector<P> all;
    for (const PieceRun &r : split) {
      const ParticleState &st = r.states[k];
      ASSERT_EQ(st.theta0.size(), st.id.size());
      for (std::size_t i = 0; i < st.id.size(); ++i)
        all.push_back({st.id[i], st.x[i], st.y[i], st.z[i], st.age[i], st.theta0[i], st.flame0[i]});
    }
    std::sort(all.begin(), all.end(), [](const P &a, const P &b) { return a.id < b.id; });
    const ParticleState &one = serial[0].states[k];
    ASSERT_EQ(all.size(), one.id.size()) << "step " << k;
    for (std::size_t i = 0; i < all.size(); ++i) {
      ASSERT_EQ(all[i].id, one.id[i]);
      ASSERT_EQ(std::memcmp(&all[i].x, &one.x[i], sizeof(double)), 0);
      ASSERT_EQ(std::memcmp(&all[i].y, &one.y[i], sizeof(double)), 0);
      ASSERT_EQ(std::memcmp(&all[i].z, &one.z[i], sizeof(double)), 0);
      ASSERT_EQ(std::memcmp(&all[i].age, &one.age[i], sizeof(double)), 0);
      ASSERT_EQ(std::memcmp(&all[i].theta0, &one.theta0[i], sizeof(float)), 0);
      ASSERT_EQ(std::memcmp(&all[i].flame0, &one.flame0[i], sizeof(float)), 0);
    }
  }
  EXPECT_EQ(serial[0].states.back().id.size() > 500, true);
}

TEST(ParticleFire, NoFireNoStateAndTheSameParticles) {
  // Without flame or smoke seeded the system keeps no fire state (48 bytes a particle), its
  // caps leave flame_max and smoke_max out, and its particles are those of the settings
  // without the fire's keys, bit for bit. With a fire: 56 bytes (θ0 and F0 as floats).
  ParticleSettings plain = settings(30, 5000, 0.5);
  plain.condensationPerStep = 20;
  plain.condensationMax = 3000;
  ParticleSettings unused = plain;
  unused.flameMax = 777; // set, but no flame or smoke seeded
  unused.smokeMax = 999;
  unused.fireTemperature = 1234.0;
  unused.buoyancy = 0.5;
  ParticleSystem a(plain, makeParticleFlowKernels<SwirlUpdraftFlow>());
  ParticleSystem b(unused, makeParticleFlowKernels<SwirlUpdraftFlow>());
  a.setExecution(oneThread());
  b.setExecution(oneThread());
  EXPECT_FALSE(b.hasFire());
  EXPECT_EQ(b.capacity(), 8000u);
  EXPECT_EQ(b.stateBytes(), ParticleSystem::stateBytesPerParticle() * b.capacity());
  TestFlow flow = verticalFlow(2000.0, 40.0);
  for (int n = 0; n < 20; ++n) {
    a.step(flow.field, n, 0.02, GroundPlane(), hugeDomain());
    b.step(flow.field, n, 0.02, GroundPlane(), hugeDomain());
  }
  EXPECT_TRUE(dump(a, flow.field) == dump(b, flow.field));
  EXPECT_TRUE(b.saveState().theta0.empty());
  std::vector<double> temperature(b.count()), flame(b.count());
  ParticleOutput out;
  out.temperature = temperature.data();
  out.flame = flame.data();
  b.output(flow.field, out);
  for (std::size_t i = 0; i < b.count(); ++i) {
    EXPECT_EQ(temperature[i], unused.ambientTemperature);
    EXPECT_EQ(flame[i], 0.0);
  }

  ParticleSettings fire = plain;
  fire.flamePerStep = 5;
  fire.flameMax = 1000;
  ParticleSystem c(fire, makeParticleFlowKernels<SwirlUpdraftFlow>());
  c.setExecution(oneThread());
  EXPECT_TRUE(c.hasFire());
  EXPECT_EQ(c.capacity(), 9000u);
  EXPECT_EQ(ParticleSystem::stateBytesPerParticle() + ParticleSystem::fireStateBytesPerParticle(),
            56u);
  EXPECT_LE(ParticleSystem::stateBytesPerParticle() + ParticleSystem::fireStateBytesPerParticle(),
            64u); // theory.md §8.1
  EXPECT_EQ(c.stateBytes(), 56u * c.capacity());
  // A checkpoint carries the scalars: restored, the next steps are the same bits.
  for (int n = 0; n < 10; ++n)
    c.step(flow.field, n, 0.02, GroundPlane(), hugeDomain());
  const ParticleState saved = c.saveState();
  EXPECT_EQ(saved.theta0.size(), c.count());
  ParticleSystem d(fire, makeParticleFlowKernels<SwirlUpdraftFlow>());
  d.setExecution(oneThread());
  d.restoreState(saved);
  for (int n = 10; n < 15; ++n) {
    c.step(flow.field, n, 0.02, GroundPlane(), hugeDomain());
    d.step(flow.field, n, 0.02, GroundPlane(), hugeDomain());
  }
  EXPECT_TRUE(fireDump(c, flow.field) == fireDump(d, flow.field));
}

TEST(ParticleFire, BadKeysNameTheKeyAndTheRange) {
  auto errorOf = [](const std::string &particles) {
    try {
      parseScene("{\"version\": 1, \"particles\": {" + particles + "}}");
    } catch (const Error &e) {
      return std::make_pair(e.key(), std::string(e.what()));
    }
    return std::make_pair(std::string(), std::string());
  };
  for (const char *key : {"cooling_time", "flame_time", "fire_radius", "fire_temperature",
                          "ambient_temperature", "fire_noise_scale", "fire_noise_time",
                          "flame_lifetime", "smoke_lifetime"}) {
    const auto e = errorOf(std::string("\"") + key + "\": 0");
    EXPECT_EQ(e.first, std::string("particles.") + key);
    EXPECT_NE(e.second.find("out of range (0, "), std::string::npos) << e.second;
  }
  for (const char *bad : {"\"buoyancy\": -0.1", "\"flame_per_step\": -1", "\"smoke_max\": -3",
                          "\"buoyancy\": 11"}) {
    const auto e = errorOf(bad);
    EXPECT_NE(e.first.find("particles."), std::string::npos) << bad;
    EXPECT_NE(e.second.find("out of range [0, "), std::string::npos) << e.second;
  }
  // A fire with a heightfield terrain: refused (64 bytes of state a particle, theory.md §8.1).
  Scene scene = defaultScene();
  scene.particles.flamePerStep = 3;
  {
    ParticleSettings s = scene.particles;
    s.device = DeviceMode::Cpu;
    ParticleSystem ps(s, makeParticleFlowKernels<StillFlow>());
    TerrainMeshView view;
    try {
      ps.setTerrain(&view, TerrainCollision::Remove);
      ADD_FAILURE() << "a fire on a terrain was accepted";
    } catch (const Error &e) {
      EXPECT_EQ(e.key(), "particles.flame_per_step");
    }
  }
}
