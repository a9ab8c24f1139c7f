// TwisterForge engine: host side of the funnel flow (theory.md §3); the equations are in
// FunnelFlow.h, next to the device-compilable evaluation.
#include "Funnel/FunnelFlow.h"

#include "Error.h"
#include "Format.h"
#include "Core/Filament.h"
#include "Funnel/ProfileKeyframes.h"
#include "Funnel/FunnelSettings.h"

#include <cmath>
#include <string>

namespace tf {

FlowField makeFlowField(FlowFieldStorage &storage, const Filament &core,
                        const FilamentParams &params, const FunnelSettings &funnel,
                        const ProfileKeyframes &profile, double time, int tableSize) {
  if (tableSize < 2)
    throw Error("funnel: the profile table needs at least 2 nodes (got " +
                std::to_string(tableSize) + ")");
  FlowField ff;
  storage.curve.fill(core);
  storage.curve.attach(ff);

  ff.circulation = params.circulation;
  ff.delta2 = params.delta2();
  ff.deltaF2 = ff.delta2; // theory.md §3.3: δ_f defaults to the core's δ
  ff.alpha = funnel.alpha;
  ff.swirl = funnel.swirl == SwirlMode::Local ? kSwirlLocal : kSwirlBiotSavart;
  switch (funnel.coreModel) {
  case CoreModel::Filament:    ff.coreModel = kCoreFilament; break;
  case CoreModel::Rankine:     ff.coreModel = kCoreRankine; break;
  case CoreModel::BurgersRott: ff.coreModel = kCoreBurgersRott; break;
  case CoreModel::Vatistas:    ff.coreModel = kCoreVatistas; break;
  }
  ff.maxWindRadius = funnel.maxWindRadius;

  ff.hasGround = params.hasGround ? 1 : 0;
  const Vec3 n = params.ground.normal;
  const double len = glm::length(n);
  if (params.hasGround && !(len > 0.0))
    throw Error("\"terrain.normal\" = " + formatVector(n) + " must be a nonzero vector",
                "terrain.normal", formatVector(n));
  const Vec3 unit = len > 0.0 ? n / len : Vec3(0.0, 0.0, 1.0);
  for (int k = 0; k < 3; ++k) {
    ff.groundPoint[k] = params.ground.point[k];
    ff.groundNormal[k] = unit[k];
  }

  // The table: nodes z_k = zMin + k dz, exactly the values profileAt() interpolates between.
  const double zMin = profile.zMin(), zMax = profile.zMax();
  const std::size_t nodes = std::size_t(tableSize);
  storage.profileRadius.resize(nodes);
  storage.profileSlope.resize(nodes);
  ff.nProfile = tableSize;
  ff.zMin = zMin;
  ff.dz = (zMax - zMin) / double(tableSize - 1);
  for (std::size_t k = 0; k < nodes; ++k) {
    const double z = zMin + double(k) * ff.dz;
    storage.profileRadius[k] = profile.radius(time, z);
    storage.profileSlope[k] = profile.slope(time, z);
  }
  ff.profileRadius = storage.profileRadius.data();
  ff.profileSlope = storage.profileSlope.data();
  // Beyond the table: the blended keyframes' C¹ extensions (theory.md §3.1).
  ff.nTop = profile.extension(time, true, ff.topSlope, ff.topLength);
  ff.nBottom = profile.extension(time, false, ff.bottomSlope, ff.bottomLength);

  // The ambient wind at this time carries the whole tornado (theory.md §3.3).
  const Vec3 wind = params.windAt(time);
  for (int k = 0; k < 3; ++k)
    ff.wind[k] = wind[k];

  // The turbulence (theory.md §3.7): off (A = 0) leaves every number of the snapshot as it was.
  if (funnel.turbulenceAmplitude != 0.0) {
    ff.turbulenceAmplitude = funnel.turbulenceAmplitude;
    ff.turbulenceLength = funnel.turbulenceLength;
    ff.turbulencePhase = time / funnel.turbulenceTime;
    ff.turbulenceSeed = funnel.turbulenceSeed;
  }
  return ff;
}

void attachSuctionVortices(FlowField &ff, FlowFieldStorage &storage,
                           const std::vector<Filament> &suction, double circulation,
                           double delta2) {
  if (suction.empty())
    return;
  storage.suctionVertices.clear();
  storage.suctionStart.assign(1, 0);
  for (const Filament &f : suction) {
    if (f.closed || f.points.size() < 2)
      throw Error("core: a suction vortex must be an open filament of at least 2 vertices");
    for (const Vec3 &q : f.points)
      for (int k = 0; k < 3; ++k)
        storage.suctionVertices.push_back(q[k]);
    storage.suctionStart.push_back(storage.suctionStart.back() + int(f.points.size()));
  }
  ff.nSuction = int(suction.size());
  ff.suctionStart = storage.suctionStart.data();
  ff.suctionVertices = storage.suctionVertices.data();
  ff.suctionCirculation = circulation;
  ff.suctionDelta2 = delta2;
}

} // namespace tf
