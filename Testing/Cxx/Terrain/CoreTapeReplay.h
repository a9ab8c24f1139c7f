// The core's tape on a ground that is not a plane (TornadoSimulation::recordCoreTape,
// setCoreTape): shared by the terrain, terrain-series and sea tests.
#pragma once

#include "Scene/Scene.h"
#include "Terrain/Terrain.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <memory>

namespace tf {

/// A core-only run of `scene` over `terrain` (null: the scene's own ground) records its tape
/// to frame `recorded`; a run of the whole scene replays it and must equal a fresh run bit
/// for bit — the core, the ground under its base (the image plane), the carried frame and
/// every particle — at frame `within` (< recorded: no core step of its own) and at `beyond`
/// (> recorded: its own steps from the tape's end on).
inline void expectCoreTapeReplay(const Scene &scene,
                                 const std::shared_ptr<const TerrainSurface> &terrain,
                                 int recorded, int within, int beyond) {
  TornadoSimulation core(coreOnlyScene(scene), terrain);
  core.recordCoreTape(std::size_t(64) << 20);
  ASSERT_TRUE(core.advanceTo(recorded));
  ASSERT_TRUE(core.coreTape());
  ASSERT_EQ(long(core.coreTape()->states.size()), core.step()) << "every step on the tape";
  TornadoSimulation replayed(scene, terrain), fresh(scene, terrain);
  replayed.setCoreTape(core.coreTape());
  const long before = replayed.coreStepCount();
  for (int frame : {within, beyond}) {
    ASSERT_TRUE(replayed.advanceTo(frame));
    ASSERT_TRUE(fresh.advanceTo(frame));
    if (frame < recorded)
      EXPECT_EQ(replayed.coreStepCount(), before) << "no own core step while the tape lasts";
    else
      EXPECT_GT(replayed.coreStepCount(), before) << "its own steps after the tape";
    ASSERT_EQ(replayed.step(), fresh.step());
    ASSERT_EQ(replayed.core().points, fresh.core().points) << "frame " << frame;
    const GroundPlane &g = replayed.dynamics().params().ground,
                      &h = fresh.dynamics().params().ground;
    EXPECT_EQ(g.point, h.point) << "the image plane, frame " << frame;
    EXPECT_EQ(g.normal, h.normal) << "the image plane, frame " << frame;
    EXPECT_EQ(replayed.coreFrameReference().normal, fresh.coreFrameReference().normal);
    ASSERT_EQ(replayed.suctionVortices().size(), fresh.suctionVortices().size());
    for (std::size_t k = 0; k < fresh.suctionVortices().size(); ++k)
      ASSERT_EQ(replayed.suctionVortices()[k].points, fresh.suctionVortices()[k].points);
    const ParticleSystem &a = *replayed.particles(), &b = *fresh.particles();
    ASSERT_GT(b.count(), 0u);
    ASSERT_EQ(a.count(), b.count()) << "frame " << frame;
    for (std::size_t i = 0; i < b.count(); ++i) {
      ASSERT_EQ(a.id()[i], b.id()[i]);
      ASSERT_EQ(a.x()[i], b.x()[i]) << "particle " << b.id()[i] << ", frame " << frame;
      ASSERT_EQ(a.y()[i], b.y()[i]) << "particle " << b.id()[i] << ", frame " << frame;
      ASSERT_EQ(a.z()[i], b.z()[i]) << "particle " << b.id()[i] << ", frame " << frame;
    }
  }
}

} // namespace tf
