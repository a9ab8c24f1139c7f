// Progress, abort and frame-by-frame stops of TornadoSimulation::advanceTo: the progress
// fractions increase from 0 to 1 (one call a substep, then 1 once); an advance aborted in the
// middle of a frame (at the end of the particle step in flight), or stopped at a whole frame, leaves a state from which a later advance
// reaches the frame bit for bit as an uninterrupted run (core, particles, time).
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <vector>

using namespace tf;

namespace {

Scene smallScene() {
  Scene s = defaultScene();
  s.core.segments = 24;
  s.core.circulation = 2.0e4;
  s.time.dt = 2e-3;
  s.time.frameInterval = 0.02; // 10 substeps a frame
  s.time.frames = 40;
  s.particles.perStep = 4;
  s.particles.stepInterval = 0.006; // particle steps of 3 core steps: 3, 3, 3, 1 a frame
  return s;
}

void expectSameState(const TornadoSimulation &a, const TornadoSimulation &b) {
  ASSERT_EQ(a.step(), b.step());
  ASSERT_EQ(a.time(), b.time());
  ASSERT_EQ(a.core().points.size(), b.core().points.size());
  for (std::size_t i = 0; i < a.core().points.size(); ++i)
    ASSERT_EQ(a.core().points[i], b.core().points[i]) << "vertex " << i;
  ASSERT_EQ(a.particles()->count(), b.particles()->count());
  for (std::size_t i = 0; i < a.particles()->count(); ++i) {
    ASSERT_EQ(a.particles()->id()[i], b.particles()->id()[i]);
    ASSERT_EQ(a.particles()->x()[i], b.particles()->x()[i]);
    ASSERT_EQ(a.particles()->y()[i], b.particles()->y()[i]);
    ASSERT_EQ(a.particles()->z()[i], b.particles()->z()[i]);
    ASSERT_EQ(a.particles()->age()[i], b.particles()->age()[i]);
  }
}

} // namespace

TEST(AdvanceControl, ProgressIncreasesFromZeroToOne) {
  TornadoSimulation s(smallScene());
  std::vector<double> seen;
  ASSERT_TRUE(s.advanceTo(7, [&](double f) {
    seen.push_back(f);
    return true;
  }));
  // 7 frames of 10 substeps: one call before each substep (0, 1/70, ..., 69/70), then 1.
  ASSERT_EQ(seen.size(), 71u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (std::size_t i = 1; i < seen.size(); ++i)
    EXPECT_GT(seen[i], seen[i - 1]) << "call " << i;
  for (std::size_t i = 0; i + 1 < seen.size(); ++i)
    EXPECT_DOUBLE_EQ(seen[i], double(i) / 70.0);

  // From frame 7 to 9: the fraction counts this advance's substeps only.
  seen.clear();
  ASSERT_TRUE(s.advanceTo(9, [&](double f) {
    seen.push_back(f);
    return true;
  }));
  ASSERT_EQ(seen.size(), 21u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_DOUBLE_EQ(seen[10], 0.5);
}

TEST(AdvanceControl, AbortMidFrameResumesToTheSameBits) {
  TornadoSimulation aborted(smallScene());
  int calls = 0;
  // Abort asked before substep 37 of 120, three frames and 7 substeps in: honoured when the
  // particle step in flight (core steps 36 to 39) ends, mid-frame.
  EXPECT_FALSE(aborted.advanceTo(12, [&](double) { return ++calls <= 37; }));
  EXPECT_EQ(aborted.step(), 39);
  EXPECT_FALSE(aborted.atFrame());
  EXPECT_EQ(aborted.currentFrame(), 3);
  // No progress after the abort was asked for, nor progress(1).
  EXPECT_EQ(calls, 38);
  // A second abort at once (the first call): nothing moves.
  EXPECT_FALSE(aborted.advanceTo(12, [](double) { return false; }));
  EXPECT_EQ(aborted.step(), 39);
  ASSERT_TRUE(aborted.advanceTo(12));

  TornadoSimulation fresh(smallScene());
  ASSERT_TRUE(fresh.advanceTo(12));
  ASSERT_GT(fresh.particles()->count(), 0u);
  expectSameState(aborted, fresh);

  // Aborted past a checkpoint (frame 10), then asked for an earlier frame and the later one
  // again: still the uninterrupted run's.
  TornadoSimulation scrubbed(smallScene());
  calls = 0;
  EXPECT_FALSE(scrubbed.advanceTo(30, [&](double) { return ++calls <= 155; }));
  EXPECT_EQ(scrubbed.step(), 156); // the end of the particle step of core steps 153 to 156
  ASSERT_TRUE(scrubbed.advanceTo(12));
  expectSameState(scrubbed, fresh);
  ASSERT_TRUE(scrubbed.advanceTo(30));
  TornadoSimulation fresh30(smallScene());
  ASSERT_TRUE(fresh30.advanceTo(30));
  expectSameState(scrubbed, fresh30);
}

TEST(AdvanceControl, FrameDoneStopsAtAWholeFrameAndResumes) {
  TornadoSimulation stopped(smallScene());
  std::vector<int> frames;
  EXPECT_FALSE(stopped.advanceTo(12, nullptr, [&](int f) {
    frames.push_back(f);
    return frames.size() < 3;
  }));
  EXPECT_EQ(frames, (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(stopped.atFrame());
  EXPECT_EQ(stopped.currentFrame(), 3);
  TornadoSimulation fresh3(smallScene());
  ASSERT_TRUE(fresh3.advanceTo(3));
  expectSameState(stopped, fresh3);

  // Never called for the target frame itself: an advance of one frame is never stopped.
  frames.clear();
  EXPECT_TRUE(stopped.advanceTo(4, nullptr, [&](int f) {
    frames.push_back(f);
    return false;
  }));
  EXPECT_TRUE(frames.empty());
  // Frame by frame to 12: the uninterrupted run's bits.
  while (!stopped.advanceTo(12, nullptr, [](int) { return false; })) {
  }
  TornadoSimulation fresh(smallScene());
  ASSERT_TRUE(fresh.advanceTo(12));
  expectSameState(stopped, fresh);
}
