#include "TornadoSimulation.h"

#include "CurveResampling.h"
#include "Error.h"
#include "FilamentFilter.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tf {

namespace {

// Largest a / ℓ allowed: the segments must stay several core radii long (SPEC §2, ℓ ≫ a).
constexpr double kMaxRadiusPerSegment = 0.25;

// An end within this fraction of a segment length of the ground is anchored on it.
constexpr double kAnchorTolerance = 0.05;

// Strength ε of the grid-scale filter applied after every core step (FilamentFilter.h): the
// zig-zag mode is damped by 2 % a step (e-folding in 50 steps, 0.05 s at dt = 1e-3), a wave
// of ten segments by 0.02 %, the tornado's large-scale motion not measurably.
constexpr double kGridScaleDamping = 0.02;

std::vector<Vec3> initialCore(const Scene &scene, double &length) {
  const CoreSettings &c = scene.core;
  std::vector<Vec3> pts = resampleCurve(c.points, c.interpolation, c.closed, c.segments);
  length = polylineLength(pts, c.closed);
  const double fractionPerSegment = c.coreRadiusFraction * c.segments;
  if (fractionPerSegment >= kMaxRadiusPerSegment) {
    std::ostringstream msg;
    msg << "core.core_radius_fraction × core.segments must be below " << kMaxRadiusPerSegment
        << " (segments at least 4 core radii long); got " << c.coreRadiusFraction << " × "
        << c.segments << " = " << fractionPerSegment;
    throw Error(msg.str());
  }
  return pts;
}

std::vector<ProfileKeyframes::Keyframe> profileKeyframes(const FunnelSettings &funnel) {
  std::vector<ProfileKeyframes::Keyframe> keys;
  for (const ProfileKeyframe &k : funnel.keyframes)
    keys.push_back({k.time, k.profile});
  return keys;
}

} // namespace

FilamentParams TornadoSimulation::filamentParams(const Scene &scene, double coreRadius) {
  FilamentParams p;
  p.circulation = scene.core.circulation;
  p.coreRadius = coreRadius;
  p.selfAdvection = scene.core.selfAdvection;
  p.wind = scene.core.wind;
  p.top = scene.core.top;
  if (scene.terrain.type != TerrainType::Plane)
    throw Error("terrain.type: \"heightfield\" is not available in this version of "
                "TwisterForge; use \"plane\"");
  p.hasGround = true;
  p.ground.point = scene.terrain.point;
  p.ground.normal = glm::normalize(scene.terrain.normal);
  p.targetSegmentLength = coreRadius / scene.core.coreRadiusFraction / scene.core.segments;
  return p;
}

CoreFlowSnapshot::CoreFlowSnapshot(const Scene &scene, const std::vector<Vec3> &corePoints,
                                   double coreRadius, double time)
    : profile_((validateScene(scene), profileKeyframes(scene.funnel))) {
  if (scene.core.closed)
    throw Error("funnel: a closed core (core.closed = true) has no funnel");
  if (!(coreRadius > 0.0) || !std::isfinite(coreRadius))
    throw Error("core radius must be a positive number, got " + std::to_string(coreRadius));
  Filament core;
  core.points = corePoints;
  flow_ = makeFlowField(storage_, core, TornadoSimulation::filamentParams(scene, coreRadius),
                        scene.funnel, profile_, time);
}

TornadoSimulation::TornadoSimulation(const Scene &scene)
    : scene_((validateScene(scene), scene)),
      initialLength_(0.0),
      initialPoints_(initialCore(scene_, initialLength_)),
      dt_(scene_.time.dt),
      substeps_(std::max(1, int(std::lround(scene_.time.frameInterval / scene_.time.dt)))),
      dynamics_(filamentParams(scene_, scene_.core.coreRadiusFraction * initialLength_)),
      profile_(profileKeyframes(scene_.funnel)) {
  if (!scene_.core.closed)
    particles_ = std::make_unique<ParticleSystem>(scene_.particles);
  const FilamentParams &p = dynamics_.params();
  const double tolerance = kAnchorTolerance * p.targetSegmentLength;
  for (std::size_t i = 0; i < initialPoints_.size(); ++i) {
    const double h = p.ground.height(initialPoints_[i]);
    if (h < -tolerance) {
      std::ostringstream msg;
      msg << "core.points: the core starts below the ground (resampled vertex " << i
          << " is " << -h << " m under terrain)";
      throw Error(msg.str());
    }
  }
  reset();
  dynamics_.anchorEnds(core_, tolerance);
  if (core_.baseAnchored)
    core_.points.front() = p.ground.project(core_.points.front());
  if (core_.topAnchored)
    core_.points.back() = p.ground.project(core_.points.back());
  initialPoints_ = core_.points;
}

int TornadoSimulation::frameAt(double t) const {
  if (!std::isfinite(t))
    return 0;
  const long k = std::lround(t / scene_.time.frameInterval);
  return int(std::clamp<long>(k, 0, scene_.time.frames - 1));
}

void TornadoSimulation::reset() {
  const bool base = core_.baseAnchored;
  const bool top = core_.topAnchored;
  core_.points = initialPoints_;
  core_.closed = scene_.core.closed;
  core_.baseAnchored = base;
  core_.topAnchored = top;
  step_ = 0;
  flowStep_ = -1;
  if (particles_)
    particles_->reset();
}

const FlowField &TornadoSimulation::flow() {
  if (!particles_)
    throw Error("funnel: a closed core (core.closed = true) has no funnel");
  if (flowStep_ != step_) {
    flow_ = makeFlowField(flowStorage_, core_, dynamics_.params(), scene_.funnel, profile_,
                          time());
    flowStep_ = step_;
  }
  return flow_;
}

bool TornadoSimulation::advanceTo(int frame, const Progress &progress) {
  frame = std::clamp(frame, 0, frameCount() - 1);
  const long target = long(frame) * substeps_;
  if (target < step_)
    reset();
  const long first = step_;
  const long total = target - first;
  while (step_ < target) {
    if (progress && !progress(double(step_ - first) / double(total)))
      return false;
    if (particles_ && (scene_.particles.perStep > 0 || particles_->count() > 0)) {
      const FlowField &f = flow();
      particles_->step(f, step_, dt_, dynamics_.params().ground,
                       defaultParticleDomain(f, dynamics_.params().ground));
    }
    dynamics_.step(core_, dt_, time());
    if (scene_.core.selfAdvection)
      dampGridScaleWaves(core_, kGridScaleDamping, filterScratch_);
    ++step_;
  }
  if (progress)
    progress(1.0);
  return true;
}

std::vector<Vec3> TornadoSimulation::coreVelocity() {
  std::vector<Vec3> v;
  dynamics_.velocity(core_, core_.points, v);
  return v;
}

} // namespace tf
