// TwisterForge engine: counter-based random numbers for particle seeding (theory.md §4).
//
// theory.md §4 asks that a run's particles do not depend on the thread count, the device or the
// number of MPI ranks. A stateful generator (one stream consumed in order) cannot give that:
// whoever draws first changes everyone else's numbers. A counter-based generator can: the
// random bits of a draw are a pure function of its key,
//
//     bits = Philox4x32-10(counter = (index, stream, step_lo, step_hi), key = (seed_lo, seed_hi))
//
// so particle `index` of step `step` gets the same numbers whichever thread, device or rank
// seeds it, and in whatever order. `stream` separates the independent draws one particle
// needs (stream 0: the first two uniforms, stream 1: the next two, ...).
//
// Philox4x32-10 is the generator of Salmon, Moraes, Dror & Shaw, "Parallel random numbers: as
// easy as 1, 2, 3" (SC'11), as implemented in Random123 (and cuRAND, and the C++26 proposal
// P2075): ten rounds of two 32×32→64-bit multiplications with the Weyl-sequence key schedule.
// It passes TestU01's BigCrush for every key; this file reproduces Random123's known-answer
// vectors bit for bit (Testing/Cxx/TestParticles.cpp, CounterRandom.KnownAnswers).
//
// Everything is inline, stateless and free of library calls, inside `omp declare target`, so
// the same function runs on the host and in an offloaded region.
#pragma once

#include <cstdint>

namespace tf {

#pragma omp declare target

/// 128 bits: the counter, or the output, of one Philox4x32 call.
struct Philox4x32Block {
  std::uint32_t v[4];
};

/// Philox4x32 with 10 rounds: a keyed bijection of 128-bit counters.
inline Philox4x32Block philox4x32_10(Philox4x32Block ctr, std::uint32_t key0,
                                     std::uint32_t key1) {
  constexpr std::uint64_t kM0 = 0xD2511F53u; // round multipliers
  constexpr std::uint64_t kM1 = 0xCD9E8D57u;
  constexpr std::uint32_t kW0 = 0x9E3779B9u; // key schedule (golden ratio, √3 − 1)
  constexpr std::uint32_t kW1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      key0 += kW0;
      key1 += kW1;
    }
    const std::uint64_t p0 = kM0 * ctr.v[0];
    const std::uint64_t p1 = kM1 * ctr.v[2];
    const std::uint32_t hi0 = std::uint32_t(p0 >> 32), lo0 = std::uint32_t(p0);
    const std::uint32_t hi1 = std::uint32_t(p1 >> 32), lo1 = std::uint32_t(p1);
    ctr.v[0] = hi1 ^ ctr.v[1] ^ key0;
    ctr.v[1] = lo1;
    ctr.v[2] = hi0 ^ ctr.v[3] ^ key1;
    ctr.v[3] = lo0;
  }
  return ctr;
}

/// A uniform double in [0, 1) from 64 random bits: the top 53 bits times 2^-53, so every
/// value is a multiple of 2^-53 and 1 is never returned.
inline double uniformFromBits(std::uint32_t hi, std::uint32_t lo) {
  const std::uint64_t bits = (std::uint64_t(hi) << 32) | lo;
  return double(bits >> 11) * (1.0 / 9007199254740992.0); // 2^-53
}

/// The Philox block of key (seed, step, index, stream).
inline Philox4x32Block counterRandomBlock(std::uint64_t seed, std::uint64_t step,
                                          std::uint32_t index, std::uint32_t stream) {
  Philox4x32Block ctr{{index, stream, std::uint32_t(step), std::uint32_t(step >> 32)}};
  return philox4x32_10(ctr, std::uint32_t(seed), std::uint32_t(seed >> 32));
}

/// Two independent uniform doubles in [0, 1) for key (seed, step, index, stream):
/// u[0] from output words 0–1, u[1] from words 2–3.
inline void counterUniform2(std::uint64_t seed, std::uint64_t step, std::uint32_t index,
                            std::uint32_t stream, double u[2]) {
  const Philox4x32Block b = counterRandomBlock(seed, step, index, stream);
  u[0] = uniformFromBits(b.v[0], b.v[1]);
  u[1] = uniformFromBits(b.v[2], b.v[3]);
}

#pragma omp end declare target

} // namespace tf
