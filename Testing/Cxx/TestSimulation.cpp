// The run driver: checkpoints make going back in time restart from the latest checkpoint
// before the frame (not from t = 0), and the frame reached that way equals, bit for bit, the
// frame of a fresh run; the memory budget bounds the checkpoints.
#include "Error.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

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
  s.particles.condensationPerStep = 0; // dust alone (the kinds: TestParticles, TestDensity)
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

// A run split into pieces, each run alone to frame 12 (no piece may ask the others: the cap
// does not bind), merged and adopted by the last piece's run: the whole run's state bit for
// bit, and it goes on as the whole run (to frame 30, where the cap binds from frame 20 on), and
// back in time from the pieces' merged checkpoints (mergePieceCheckpoints).
// Where a piece alone would need the others (the cap binds before the frame), it asks.
TEST(Simulation, PiecesRunAloneMergeIntoTheWholeRun) {
  Scene scene = smallScene();
  scene.particles.lifetime = 10.0;
  scene.particles.max = 4 * 10 * 20; // seeds a core step × core steps a frame × 20 frames
  TornadoSimulation whole(scene);
  ASSERT_TRUE(whole.advanceTo(12));
  ASSERT_GE(whole.checkpointCount(), 1u) << "frame 10";
  TornadoSimulation whole15(scene);
  ASSERT_TRUE(whole15.advanceTo(15));
  for (int pieces : {1, 2, 3}) {
    std::vector<std::unique_ptr<TornadoSimulation>> runs;
    std::vector<ParticleState> states;
    std::vector<std::vector<ParticleCheckpoint>> checkpoints;
    int asked = 0;
    for (int piece = 0; piece < pieces; ++piece) {
      runs.push_back(std::make_unique<TornadoSimulation>(scene));
      ParticlePartition partition;
      partition.piece = piece;
      partition.pieces = pieces;
      partition.sum = [&asked](std::int64_t *, int) { ++asked; };
      runs.back()->setParticlePartition(partition);
      ASSERT_TRUE(runs.back()->advanceTo(12));
      states.push_back(runs.back()->particles()->saveState());
      for (std::int64_t id : states.back().id)
        ASSERT_EQ(id % pieces, piece);
      checkpoints.push_back(runs.back()->checkpointParticles());
      ASSERT_EQ(checkpoints.back().size(), whole.checkpointCount());
    }
    EXPECT_EQ(asked, 0) << pieces << " pieces";
    std::vector<const ParticleState *> all;
    for (const ParticleState &st : states)
      all.push_back(&st);
    std::vector<const std::vector<ParticleCheckpoint> *> allCheckpoints;
    for (const std::vector<ParticleCheckpoint> &c : checkpoints)
      allCheckpoints.push_back(&c);
    TornadoSimulation &adopted = *runs.back();
    adopted.adoptWholeParticles(mergePieceStates(all), mergePieceCheckpoints(allCheckpoints));
    EXPECT_EQ(adopted.particles()->partition().pieces, 1);
    EXPECT_EQ(adopted.checkpointCount(), whole.checkpointCount()) << pieces << " pieces";
    expectSameState(adopted, whole);
    ASSERT_TRUE(adopted.advanceTo(30));
    TornadoSimulation fresh(scene);
    ASSERT_TRUE(fresh.advanceTo(30));
    expectSameState(adopted, fresh);
    // Back in time: from the merged checkpoint of frame 10, the whole run's frame 15.
    ASSERT_TRUE(adopted.advanceTo(15));
    EXPECT_EQ(adopted.lastStartFrame(), 10) << pieces << " pieces: not from its checkpoint";
    expectSameState(adopted, whole15);
  }
  // A checkpoint that some piece lacks is left out of the merge.
  {
    std::vector<ParticleCheckpoint> a(2), b(1);
    a[0].step = 0;
    a[1].step = 400;
    b[0].step = 400;
    for (ParticleCheckpoint *c : {&a[0], &a[1], &b[0]})
      c->particles.lastStep = c->step - 1;
    a[1].particles.id = {0, 2};
    b[0].particles.id = {1};
    for (ParticleCheckpoint *c : {&a[1], &b[0]})
      for (auto *v : {&c->particles.x, &c->particles.y, &c->particles.z, &c->particles.age})
        v->assign(c->particles.id.size(), 0.0);
    const std::vector<ParticleCheckpoint> merged = mergePieceCheckpoints({&a, &b});
    ASSERT_EQ(merged.size(), 1u);
    EXPECT_EQ(merged[0].step, 400);
    EXPECT_EQ(merged[0].particles.id, (std::vector<std::int64_t>{0, 1, 2}));
  }
  // Alone to frame 30, a piece asks for the others' counts once the cap can bind.
  TornadoSimulation piece(scene);
  ParticlePartition partition;
  partition.pieces = 2;
  int asked = 0;
  partition.sum = [&asked](std::int64_t *, int) { ++asked; };
  piece.setParticlePartition(partition);
  ASSERT_TRUE(piece.advanceTo(19));
  EXPECT_EQ(asked, 0);
  ASSERT_TRUE(piece.advanceTo(30));
  EXPECT_GT(asked, 0);
  // Only a state of the run's step.
  const ParticleState at12 = whole.particles()->saveState();
  TornadoSimulation early(scene);
  ASSERT_TRUE(early.advanceTo(3));
  EXPECT_THROW(early.adoptWholeParticles(mergePieceStates({&at12})), Error);
}

// The core's tape: a core-only run records its history (to frame 20); a run of the whole
// scene replays it instead of its own core steps, then (from frame 20 on) steps itself: the
// same core and particles as a fresh run, bit for bit, at frames 12 and 30; with suction
// vortices too. A tape of too few bytes records nothing; a replay starts at t = 0 only.
TEST(Simulation, ACoreTapeReplaysTheCoresOwnSteps) {
  for (int suction : {0, 2}) {
    Scene scene = smallScene();
    scene.core.suctionVortices = suction;
    TornadoSimulation core(coreOnlyScene(scene));
    core.recordCoreTape(std::size_t(64) << 20);
    ASSERT_TRUE(core.advanceTo(20));
    ASSERT_TRUE(core.coreTape());
    EXPECT_EQ(core.coreTape()->states.size(), 20u * 10u); // 10 core steps a frame
    TornadoSimulation replayed(scene);
    replayed.setCoreTape(core.coreTape());
    const long before = replayed.coreStepCount();
    ASSERT_TRUE(replayed.advanceTo(12));
    EXPECT_EQ(replayed.coreStepCount(), before) << "no own core step while the tape lasts";
    TornadoSimulation fresh(scene);
    ASSERT_TRUE(fresh.advanceTo(12));
    expectSameState(replayed, fresh);
    EXPECT_EQ(replayed.coreFrameReference().normal, fresh.coreFrameReference().normal);
    EXPECT_EQ(replayed.coreFrameReference().tangent, fresh.coreFrameReference().tangent);
    for (std::size_t k = 0; k < fresh.suctionVortices().size(); ++k)
      ASSERT_EQ(replayed.suctionVortices()[k].points, fresh.suctionVortices()[k].points);
    ASSERT_TRUE(replayed.advanceTo(30));
    EXPECT_GT(replayed.coreStepCount(), before); // its own steps after frame 20
    ASSERT_TRUE(fresh.advanceTo(30));
    expectSameState(replayed, fresh);
    EXPECT_THROW(replayed.setCoreTape(core.coreTape()), Error); // not at t = 0
  }
  TornadoSimulation small(coreOnlyScene(smallScene()));
  small.recordCoreTape(100); // fewer bytes than one state
  ASSERT_TRUE(small.advanceTo(3));
  EXPECT_TRUE(small.coreTape()->states.empty());
}

// core.base (theory.md §2.3, "Ends"): "ground" puts a base sketched 60 m above the plane onto
// it and keeps it there, frame after frame; "aloft" leaves it where the sketch put it, free;
// a base below the ground is an error either way.
TEST(Simulation, BaseOnTheGroundWhateverItsStartingHeight) {
  Scene s = smallScene();
  for (Vec3 &p : s.core.points)
    p.z += 60.0;
  {
    TornadoSimulation sim(s);
    ASSERT_TRUE(sim.core().baseAnchored);
    EXPECT_EQ(sim.core().points.front().z, 0.0);
    for (int frame = 1; frame < 10; ++frame) {
      ASSERT_TRUE(sim.advanceTo(frame));
      EXPECT_LE(std::abs(sim.core().points.front().z), 1e-9) << "frame " << frame;
    }
  }
  s.core.base = CoreBase::Aloft;
  {
    TornadoSimulation sim(s);
    EXPECT_FALSE(sim.core().baseAnchored);
    EXPECT_EQ(sim.core().points.front().z, 60.0);
    ASSERT_TRUE(sim.advanceTo(9));
    EXPECT_GT(sim.core().points.front().z, 30.0); // free, nowhere near the ground
  }
  // Aloft is free even on the ground: the sketch's base at z = 0 is not anchored.
  Scene onGround = smallScene();
  onGround.core.base = CoreBase::Aloft;
  EXPECT_FALSE(TornadoSimulation(onGround).core().baseAnchored);
  EXPECT_TRUE(TornadoSimulation(smallScene()).core().baseAnchored);
  // Below the ground: refused, whatever core.base says.
  for (CoreBase base : {CoreBase::Ground, CoreBase::Aloft}) {
    Scene below = smallScene();
    below.core.base = base;
    for (Vec3 &p : below.core.points)
      p.z -= 30.0;
    try {
      TornadoSimulation sim(below);
      ADD_FAILURE() << "a core below the ground must be refused";
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find("below the ground"), std::string::npos) << e.what();
    }
  }
}
