// The run driver: checkpoints make going back in time restart from the latest checkpoint
// before the frame (not from t = 0), and the frame reached that way equals, bit for bit, the
// frame of a fresh run; the memory budget bounds the checkpoints.
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

using namespace tf;

namespace {

Scene smallScene() {
  Scene s = defaultScene();
  s.core.segments = 24;
  s.core.circulation = 2.0e4;
  s.time.dt = 2e-3;
  s.time.frameInterval = 0.02;
  s.time.frames = 40;
  s.particles.perStep = 4;
  return s;
}

void expectSameState(const TornadoSimulation &a, const TornadoSimulation &b) {
  ASSERT_EQ(a.step(), b.step());
  ASSERT_EQ(a.core().points.size(), b.core().points.size());
  for (std::size_t i = 0; i < a.core().points.size(); ++i)
    ASSERT_EQ(a.core().points[i], b.core().points[i]) << "vertex " << i;
  ASSERT_EQ(a.particles()->count(), b.particles()->count());
  for (std::size_t i = 0; i < a.particles()->count(); ++i) {
    ASSERT_EQ(a.particles()->id()[i], b.particles()->id()[i]);
    ASSERT_EQ(a.particles()->x()[i], b.particles()->x()[i]);
    ASSERT_EQ(a.particles()->z()[i], b.particles()->z()[i]);
    ASSERT_EQ(a.particles()->age()[i], b.particles()->age()[i]);
  }
}

} // namespace

TEST(Simulation, BackwardsRestartsFromTheLatestCheckpoint) {
  TornadoSimulation scrubbed(smallScene());
  scrubbed.setCheckpointPolicy(10, std::size_t(64) << 20);
  ASSERT_TRUE(scrubbed.advanceTo(35));
  EXPECT_EQ(scrubbed.checkpointCount(), 3u); // frames 10, 20, 30
  ASSERT_TRUE(scrubbed.advanceTo(23));
  EXPECT_EQ(scrubbed.lastStartFrame(), 20);
  ASSERT_TRUE(scrubbed.advanceTo(7));
  EXPECT_EQ(scrubbed.lastStartFrame(), 0);
  ASSERT_TRUE(scrubbed.advanceTo(35));
  EXPECT_EQ(scrubbed.lastStartFrame(), 30); // forward from the checkpoint at 30, not from 7

  TornadoSimulation fresh(smallScene());
  ASSERT_TRUE(fresh.advanceTo(35));
  ASSERT_GT(fresh.particles()->count(), 0u);
  expectSameState(scrubbed, fresh);

  ASSERT_TRUE(scrubbed.advanceTo(23));
  TornadoSimulation fresh23(smallScene());
  ASSERT_TRUE(fresh23.advanceTo(23));
  expectSameState(scrubbed, fresh23);
}

TEST(Simulation, CheckpointsStayWithinTheBudget) {
  TornadoSimulation s(smallScene());
  // Room for a few checkpoints of this run (up to 1600 particles × 40 B each): the interval
  // doubles as the run grows, and the memory stays within the budget.
  const std::size_t budget = 150000;
  s.setCheckpointPolicy(2, budget);
  for (int frame = 1; frame < 40; ++frame) {
    ASSERT_TRUE(s.advanceTo(frame));
    ASSERT_LE(s.checkpointBytes(), budget) << "frame " << frame;
  }
  EXPECT_GE(s.checkpointCount(), 1u);
  EXPECT_LT(s.checkpointCount(), 19u); // every 2nd frame without the budget
  ASSERT_TRUE(s.advanceTo(15));
  EXPECT_GT(s.lastStartFrame(), 0);
  TornadoSimulation fresh(smallScene());
  ASSERT_TRUE(fresh.advanceTo(15));
  expectSameState(s, fresh);
}

TEST(Simulation, NoBudgetNoCheckpoints) {
  TornadoSimulation s(smallScene());
  s.setCheckpointPolicy(1, 0);
  ASSERT_TRUE(s.advanceTo(20));
  EXPECT_EQ(s.checkpointCount(), 0u);
  ASSERT_TRUE(s.advanceTo(10));
  EXPECT_EQ(s.lastStartFrame(), 0);
}
