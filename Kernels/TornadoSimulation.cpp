#include "TornadoSimulation.h"

#include "Core/CurveResampling.h"
#include "Error.h"
#include "Format.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <unistd.h>

namespace tf {

namespace {

/// The index of the vertex of `points` nearest to p (0 when there are none).
std::size_t nearestVertex(const std::vector<Vec3> &points, const Vec3 &p) {
  std::size_t best = 0;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < points.size(); ++j) {
    const double e = glm::length(points[j] - p);
    if (e < bestDistance) {
      bestDistance = e;
      best = j;
    }
  }
  return best;
}

// An end within this fraction of a segment length of the ground is anchored on it.
constexpr double kAnchorTolerance = 0.05;

std::vector<Vec3> initialCore(const Scene &scene, double &length) {
  const CoreSettings &c = scene.core;
  std::vector<Vec3> pts = resampleCurve(c.points, c.interpolation, c.closed, c.segments);
  length = polylineLength(pts, c.closed);
  return pts;
}

/// The memory a run may use: half the physical memory (or of the cgroup's limit, when lower).
double machineMemoryCap() {
  double total = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  for (const char *path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(path);
    double limit = 0.0;
    if (in >> limit && limit > 0.0)
      total = std::min(total, limit);
  }
  return total > 0.0 ? 0.5 * total : kParticleMemoryCapBytes;
}

void checkParticleMemory(const Scene &scene) {
  const double need = particleMemoryBytes(scene.particles, scene.terrain.type);
  const double cap = machineMemoryCap();
  if (need <= cap)
    return;
  const double perParticle =
      need / (double(scene.particles.max) + double(scene.particles.condensationMax) +
              double(flameCap(scene.particles)) + double(smokeCap(scene.particles)));
  std::ostringstream msg;
  msg.precision(3);
  msg << "\"particles.max\" = " << scene.particles.max << " (with condensation_max = "
      << scene.particles.condensationMax << ") needs about " << need / 1073741824.0
      << " GiB, above half of this machine's memory (" << cap / 1073741824.0
      << " GiB): allowed range here [0, " << static_cast<long long>(cap / perParticle)
      << (fireEnabled(scene.particles) ? "] for the four kinds together"
                                        : "] for the two together");
  throw Error(msg.str(), "particles.max", std::to_string(scene.particles.max));
}

// A core whose remeshing multiplies its vertices is blowing up (a tangle or a kink the step
// cannot resolve: each split segment splits again, and the O(N²) velocity makes the run crawl
// and then exhaust memory). Stop it with an error instead.
constexpr std::size_t kMaxVertexGrowth = 8;     // × the initial vertex count (+ kVertexSlack)
constexpr std::size_t kVertexSlack = 64;
constexpr std::size_t kMaxCoreVertices = 100000;

template <class Advice>
void checkGrowth(const Filament &core, std::size_t initial, double t, const Advice &advice) {
  const std::size_t limit = std::min(kMaxCoreVertices, kMaxVertexGrowth * initial + kVertexSlack);
  if (core.points.size() <= limit)
    return;
  std::ostringstream msg;
  msg << "core: the filament blew up at t = " << formatRounded(t, 6) << " s: remeshing grew it from " << initial
      << " to " << core.points.size() << " vertices (more than " << limit
      << " allowed), a tangle or kink (for example of a core lying close to the ground); "
      << advice();
  throw Error(msg.str());
}

/// A core given from outside (the Core output read back by TornadoVelocity): enough finite,
/// distinct points.
void checkCorePoints(const std::vector<Vec3> &points) {
  if (points.size() < 2)
    throw Error("core points: " + std::to_string(points.size()) + " given, at least 2 needed");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 &q = points[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
      throw Error("core points: point " + std::to_string(i) + " is not finite");
    if (i > 0 && glm::length(q - points[i - 1]) <= 0.0)
      throw Error("core points: point " + std::to_string(i) + " coincides with point " +
                  std::to_string(i - 1) + " (segments must have a positive length)");
  }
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
  p.windKeyframes = scene.core.windKeyframes;
  p.top = scene.core.top;
  // The smoothing (CoreSmoothing.h) of a self-advecting core; a static core only translates.
  p.smoothingRate = scene.core.selfAdvection ? scene.core.smoothing : 0.0;
  p.hasGround = true;
  if (scene.terrain.type == TerrainType::Plane) {
    p.ground.point = scene.terrain.point;
    p.ground.normal = glm::normalize(scene.terrain.normal);
  } else {
    // A heightfield: the tangent plane under the base, set by the simulation (followTerrain).
    // Without a simulation (CoreFlowSnapshot), the horizontal plane through the base.
    p.ground.point = scene.core.points.empty() ? Vec3(0.0) : scene.core.points.front();
    p.ground.normal = Vec3(0.0, 0.0, 1.0);
  }
  p.targetSegmentLength = coreRadius / scene.core.coreRadiusFraction / scene.core.segments;
  return p;
}

FilamentParams TornadoSimulation::suctionParams(const Scene &scene, const FilamentParams &core) {
  FilamentParams p = core;
  p.circulation = scene.core.suctionCirculationFraction * scene.core.circulation;
  // Their tops are not held by the parent storm: they orbit with the rest of the filament.
  p.top = TopMode::Free;
  return p;
}

std::vector<Filament> TornadoSimulation::initialSuctionVortices(const Scene &scene,
                                                                const Filament &core,
                                                                const FilamentDynamics &dynamics,
                                                                const CoreFrameReference &frame,
                                                                const ProfileKeyframes &profile) {
  std::vector<Filament> out;
  const int count = scene.core.suctionVortices;
  if (count <= 0 || core.closed || core.points.size() < 2)
    return out;
  const FilamentGeometry g = filamentGeometry(core, dynamics, &frame);
  const GroundPlane &ground = dynamics.params().ground;
  const double fraction = scene.core.suctionRadius * scene.funnel.maxWindRadius;
  for (int k = 0; k < count; ++k) {
    // Equal angles about the core, in its (rotation-minimizing) vertex frames.
    const double phi = 2.0 * kPi * double(k) / double(count);
    const double c = std::cos(phi), s = std::sin(phi);
    Filament f;
    f.closed = false;
    f.baseAnchored = core.baseAnchored;
    f.topAnchored = false;
    f.points.reserve(core.points.size());
    for (std::size_t i = 0; i < core.points.size(); ++i) {
      const double radius = fraction * profile.radius(0.0, g.arcLength[i]); // R(z) = s κ f_0(z)
      f.points.push_back(core.points[i] + radius * (c * g.normal[i] + s * g.binormal[i]));
    }
    if (f.baseAnchored)
      f.points.front() = ground.project(f.points.front());
    out.push_back(std::move(f));
  }
  return out;
}

CoreFlowSnapshot::CoreFlowSnapshot(const Scene &scene, const std::vector<Vec3> &corePoints,
                                   double coreRadius, double time,
                                   const std::vector<std::vector<Vec3>> &suctionPoints)
    : profile_((validateScene(scene), profileKeyframes(scene.funnel))) {
  if (scene.core.closed)
    throw Error("funnel: a closed core (core.closed = true) has no funnel", "core.closed", "true");
  if (!(coreRadius > 0.0) || !std::isfinite(coreRadius))
    throw Error("core radius must be a positive number, got " + formatNumber(coreRadius));
  if (!std::isfinite(time))
    throw Error("time must be finite, got " + formatNumber(time));
  checkCorePoints(corePoints);
  Filament core;
  core.points = corePoints;
  FilamentParams params = TornadoSimulation::filamentParams(scene, coreRadius);
  if (scene.terrain.type == TerrainType::Heightfield)
    params.ground.point = corePoints.front(); // the level of the given core's base
  if (scene.terrain.type == TerrainType::Sea && !corePoints.empty()) {
    // The image plane: the sea's tangent plane under the given core's base at that time.
    SeaSurface sea(seaField(scene.terrain));
    sea.setTime(time);
    sea.tangentPlane(corePoints.front().x, corePoints.front().y, params.ground);
  }
  flow_ = makeFlowField(storage_, core, params, scene.funnel, profile_, time);
  std::vector<Filament> suction;
  for (const std::vector<Vec3> &points : suctionPoints) {
    checkCorePoints(points);
    Filament f;
    f.points = points;
    suction.push_back(std::move(f));
  }
  attachSuctionVortices(flow_, storage_, suction,
                        scene.core.suctionCirculationFraction * scene.core.circulation,
                        scene.core.suctionCoreRadius * scene.core.suctionCoreRadius);
}

std::shared_ptr<const TerrainSurface> TornadoSimulation::loadTerrain(const Scene &scene) {
  if (scene.terrain.type != TerrainType::Heightfield)
    return nullptr;
  const std::string &file = scene.terrain.file;
  const auto dot = file.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : file.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".csv")
    throw Error("\"terrain.file\" = \"" + file + "\": the engine reads .csv files of x,y,z points; "
                "a .vti height field, .vtp points or a .vti.series are read by the ParaView source and the "
                "twisterforge command line (or give the terrain to the simulation)",
                "terrain.file", "\"" + file + "\"");
  TerrainOptions options;
  options.simplifyError = scene.terrain.simplifyError;
  try {
    return std::make_shared<const TerrainSurface>(readTerrainCsv(file), options);
  } catch (const Error &e) {
    // A file that cannot be read or holds no terrain: an error about terrain.file (unless it
    // names its own key, terrain.simplify_error).
    if (!e.key().empty())
      throw;
    throw Error(e.what(), "terrain.file", "\"" + file + "\"");
  }
}

TornadoSimulation::TornadoSimulation(const Scene &scene,
                                     std::shared_ptr<const TerrainSurface> terrain)
    : scene_((validateScene(scene), scene)),
      initialLength_(0.0),
      initialPoints_(initialCore(scene_, initialLength_)),
      dt_(scene_.time.dt),
      substeps_(std::max(1, int(std::lround(scene_.time.frameInterval / scene_.time.dt)))),
      particleSteps_(std::max(1, int(std::lround(scene_.particles.stepInterval / scene_.time.dt)))),
      terrain_(scene_.terrain.type == TerrainType::Heightfield
                   ? (terrain ? std::move(terrain) : loadTerrain(scene_))
                   : nullptr),
      sea_(scene_.terrain.type == TerrainType::Sea
               ? std::make_shared<SeaSurface>(seaField(scene_.terrain))
               : nullptr),
      dynamics_(filamentParams(scene_, scene_.core.coreRadiusFraction * initialLength_)),
      profile_(profileKeyframes(scene_.funnel)) {
  fieldVaries_ = profile_.size() > 1 || !dynamics_.params().windKeyframes.empty() ||
                 scene_.funnel.turbulenceAmplitude != 0.0;
  if (terrain_ && terrain_->frameCount() > 1) {
    if (scene_.solids.source != SolidsSource::None)
      throw Error("\"solids.source\" must be \"none\" with a terrain series (terrain.file \"" +
                      scene_.terrain.file + "\", a ground that moves): allowed \"none\"",
                  "solids.source", "");
    moving_ = std::make_shared<MovingTerrain>(terrain_);
    ground_ = moving_;
  } else if (terrain_)
    ground_ = terrain_;
  else if (sea_)
    ground_ = sea_;
  else
    ground_ = std::make_shared<const PlaneSurface>(dynamics_.params().ground);
  if (!scene_.core.closed) {
    checkParticleMemory(scene_);
    particles_ = std::make_unique<ParticleSystem>(scene_.particles);
    if (terrain_)
      particles_->setTerrain(terrainMesh(), scene_.terrain.collision, moving_ != nullptr);
  } else if (scene_.debris.count > 0 || scene_.solids.source != SolidsSource::None) {
    throw Error("debris, solids: a closed core (core.closed = true) has no funnel to carry "
                "them; set debris.count to 0 and solids.source to \"none\"");
  }
  const double tolerance = kAnchorTolerance * dynamics_.params().targetSegmentLength;
  if (sea_) {
    GroundPlane tangent;
    sea_->setTime(0.0);
    sea_->tangentPlane(initialPoints_.front().x, initialPoints_.front().y, tangent);
    dynamics_.setGround(tangent);
  }
  if (terrain_) {
    const Vec3 &b = initialPoints_.front();
    const double *box = terrain_->bounds();
    GroundPlane tangent;
    if (moving_)
      moving_->setTime(0.0);
    if (!ground_->tangentPlane(b.x, b.y, tangent)) {
      std::ostringstream msg;
      msg << "core.points: the core's base (x = " << formatNumber(b.x) << ", y = "
          << formatNumber(b.y) << ") lies outside the terrain (its xy extent is x in ["
          << formatNumber(box[0]) << ", " << formatNumber(box[1]) << "], y in ["
          << formatNumber(box[2]) << ", " << formatNumber(box[3]) << "])";
      throw Error(msg.str(), "core.points", "");
    }
    dynamics_.setGround(tangent);
  }
  for (std::size_t i = 0; i < initialPoints_.size(); ++i) {
    // Vertical height above the terrain (a vertex outside its extent is not checked), or the
    // height along the plane's normal.
    const double h = terrain_ || sea_ ? ground_->heightAbove(initialPoints_[i])
                                      : dynamics_.params().ground.height(initialPoints_[i]);
    if (h < -tolerance && std::isfinite(h)) {
      std::ostringstream msg;
      const char *ground = terrain_ ? "terrain" : sea_ ? "sea" : "ground";
      msg << "core.points: the core starts below the " << ground << " (resampled vertex " << i
          << " is " << formatNumber(-h) << " m under the " << ground << ")";
      throw Error(msg.str(), "core.points", "");
    }
  }
  reset();
  const FilamentParams &p = dynamics_.params();
  dynamics_.anchorEnds(core_, tolerance);
  // core.base (theory.md §2.3, "Ends"): "ground" puts the base onto the ground below it (a
  // terrain's surface: followTerrain) whatever its starting height, and keeps it there;
  // "aloft" leaves it free, even on the ground. The top end stays anchored by the tolerance
  // (a half ring with both feet on the ground).
  if (!core_.closed && dynamics_.params().hasGround)
    core_.baseAnchored = scene_.core.base == CoreBase::Ground;
  if (core_.baseAnchored)
    core_.points.front() = p.ground.project(core_.points.front());
  if (core_.topAnchored)
    core_.points.back() = p.ground.project(core_.points.back());
  followTerrain();
  initialPoints_ = core_.points;
  frame_ = CoreFrameReference::initial(core_);
  if (scene_.core.suctionVortices > 0 && !core_.closed) {
    // The suction vortices (theory.md §2.8), from the core at t = 0.
    suctionDynamics_.assign(std::size_t(scene_.core.suctionVortices),
                            FilamentDynamics(suctionParams(scene_, dynamics_.params())));
    suction_ = initialSuctionVortices(scene_, core_, dynamics_, frame_, profile_);
    parentFlow_ = std::make_unique<ParentVortexFlow>(scene_.funnel, profile_);
    followTerrain(); // their image plane, and their bases onto a terrain
    initialSuction_ = suction_;
  }
  resetBodies();
}

void TornadoSimulation::resetBodies() {
  debris_.reset();
  solids_.reset();
  if (!particles_)
    return; // a closed core: neither (checked in the constructor)
  if (scene_.debris.count > 0 || hasDebrisPoints_) {
    debris_ = std::make_unique<DebrisSystem>(scene_.debris);
    if (hasDebrisPoints_) {
      for (const Vec3 &p : debrisPoints_) {
        double z = 0.0;
        Vec3 n;
        const bool over = ground_->heightAt(p.x, p.y, z, n);
        const bool resting = over && p.z - z <= 1e-3;
        debris_->add(resting ? Vec3(p.x, p.y, std::max(p.z, z)) : p, Vec3(0.0),
                     scene_.debris.mass, scene_.debris.size, !resting);
      }
    } else {
      const Vec3 center = scene_.debris.emitAtCore
                              ? dynamics_.params().ground.project(initialPoints_.front())
                              : scene_.debris.emitCenter;
      debris_->emitOnGround(*ground_, center);
    }
  }
  if (scene_.solids.source != SolidsSource::None || hasSolidPieces_) {
    if (!hasSolidPieces_) {
      // solids.source "file": the VTK layer (the ParaView source, the command line) reads the
      // pieces and hands them over with setSolidPieces(); until then there are none.
      if (scene_.solids.source == SolidsSource::File)
        return;
      solidPieces_ = houseOfPlanks(scene_.solids, *ground_);
    }
    solids_ = std::make_unique<SolidsSystem>(scene_.solids, solidPieces_, *ground_, dt_);
  }
}

void TornadoSimulation::setDebrisPoints(std::vector<Vec3> points) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y) || !std::isfinite(points[i].z))
      throw Error("debris points: point " + std::to_string(i) + " is not finite");
  debrisPoints_ = std::move(points);
  hasDebrisPoints_ = true;
  checkpoints_.clear();
  reset();
}

void TornadoSimulation::setSolidPieces(std::vector<SolidPiece> pieces) {
  solidPieces_ = std::move(pieces);
  hasSolidPieces_ = true;
  checkpoints_.clear();
  reset();
}

void TornadoSimulation::followTerrain() {
  if (sea_)
    sea_->setTime(time()); // the water surface now
  if (moving_)
    moving_->setTime(time()); // the terrain series now
  if ((!terrain_ && !sea_) || core_.points.empty())
    return;
  Vec3 &b = core_.points.front();
  double z = 0.0;
  Vec3 n;
  if (!ground_->heightAt(b.x, b.y, z, n)) {
    const double *box = terrain_->bounds();
    std::ostringstream msg;
    msg << "terrain: the core's base left the terrain at t = " << formatNumber(time())
        << " s (x = " << formatNumber(b.x) << ", y = " << formatNumber(b.y)
        << "; the terrain covers x in [" << formatNumber(box[0]) << ", " << formatNumber(box[1])
        << "], y in [" << formatNumber(box[2]) << ", " << formatNumber(box[3])
        << "]); use a larger terrain or a shorter run";
    throw Error(msg.str());
  }
  if (core_.baseAnchored)
    b.z = z;
  GroundPlane tangent;
  tangent.point = Vec3(b.x, b.y, z);
  tangent.normal = n;
  dynamics_.setGround(tangent);
  // The suction vortices: the same image plane, their anchored bases onto the surface.
  for (std::size_t k = 0; k < suction_.size(); ++k) {
    suctionDynamics_[k].setGround(tangent);
    Vec3 &sb = suction_[k].points.front();
    double zs = 0.0;
    Vec3 ns;
    if (suction_[k].baseAnchored && ground_->heightAt(sb.x, sb.y, zs, ns))
      sb.z = zs;
  }
  if (core_.topAnchored) { // a foot of a half ring: back onto the surface too
    Vec3 &t = core_.points.back();
    double zt = 0.0;
    Vec3 nt;
    if (ground_->heightAt(t.x, t.y, zt, nt))
      t.z = zt;
  }
  flowStep_ = -1;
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
  suction_ = initialSuction_;
  step_ = 0;
  flowStep_ = -1;
  coreStepEnd_ = -1;
  pendingStep_ = -1;
  if (particles_)
    particles_->reset();
  followTerrain();
  frame_ = CoreFrameReference::initial(core_);
  if (debris_ || solids_ || hasDebrisPoints_ || hasSolidPieces_)
    resetBodies();
}

double TornadoSimulation::relief() const {
  if (terrain_)
    return terrain_->zMax() - terrain_->zMin();
  if (sea_)
    return 2.0 * seaAmplitudeSum(sea_->field()); // crest to trough, at most
  return 0.0;
}

ParticleDomain TornadoSimulation::particleDomain() { return particleDomainOf(flow()); }

ParticleDomain TornadoSimulation::particleDomainOf(const FlowField &f) const {
  ParticleDomain domain = defaultParticleDomain(f, dynamics_.params().ground);
  if (terrain_ || sea_) {
    // The terrain pass (or the sea's lift) keeps what goes under the ground, not the tangent
    // plane; the domain's top makes room for the relief.
    domain.groundTolerance = std::numeric_limits<double>::infinity();
    domain.top += relief();
  }
  return domain;
}

DensityBox TornadoSimulation::densityBox() {
  // With a terrain the particles may lie below the tangent plane by up to its relief.
  const double below = relief();
  return densityBoxOfDomain(flow(), dynamics_.params().ground, particleDomain(), below);
}

void TornadoSimulation::setParticlePartition(const ParticlePartition &partition) {
  if (particles_)
    particles_->setPartition(partition);
  checkpoints_.clear();
  reset();
}

void TornadoSimulation::recordCoreTape(std::size_t maxBytes) {
  tape_ = std::make_shared<CoreTape>();
  tape_->maxBytes = maxBytes;
  recordCoreStep();
}

void TornadoSimulation::recordCoreStep() {
  // Contiguous from step 1. The ground's state is not on the tape: it is a function of the
  // core's base and the time (followTerrain), which the replay calls as the core step does.
  if (!tape_ || step_ != long(tape_->states.size()) + 1)
    return;
  CoreTape::State state;
  state.core = core_.points;
  state.suction.reserve(suction_.size());
  std::size_t bytes = sizeof(CoreTape::State) + state.core.size() * sizeof(Vec3);
  for (const Filament &f : suction_) {
    state.suction.push_back(f.points);
    bytes += f.points.size() * sizeof(Vec3) + sizeof(std::vector<Vec3>);
  }
  state.frame = frame_;
  if (tape_->bytes + bytes > tape_->maxBytes)
    return;
  tape_->bytes += bytes;
  tape_->states.push_back(std::move(state));
}

void TornadoSimulation::setCoreTape(std::shared_ptr<const CoreTape> tape) {
  if (step_ != 0)
    throw Error("core: a tape of the core is replayed from t = 0 only");
  replay_ = std::move(tape);
}

bool TornadoSimulation::replayCoreStep() {
  // Up to the tape's last whole frame: a frame ends every core step (theory.md §2.4), so the
  // run's own steps can take over there.
  if (!replay_)
    return false;
  const long whole = long(replay_->states.size()) / substeps_ * substeps_;
  if (step_ + 1 > whole)
    return false;
  const CoreTape::State &state = replay_->states[std::size_t(step_)];
  if (state.suction.size() != suction_.size())
    return false;
  ++step_;
  core_.points = state.core;
  for (std::size_t k = 0; k < suction_.size(); ++k)
    suction_[k].points = state.suction[k];
  frame_ = state.frame;
  coreStepEnd_ = -1; // no own core step in progress
  // The ground at the new time and under the recorded base, as the core's own step leaves it
  // (the image plane, the sea's and the terrain series' time): the recorded base is already
  // on it, so this only sets what depends on it, the same bits.
  followTerrain();
  return true;
}

void TornadoSimulation::adoptWholeParticles(const ParticleState &whole,
                                             std::vector<ParticleCheckpoint> checkpoints) {
  if (!particles_)
    return;
  if (!atFrame() || pendingStep_ >= 0)
    throw Error("particles: a split run becomes the whole run only at a whole frame");
  const std::int64_t last = particles_->lastStep();
  if (whole.lastStep != last)
    throw Error("particles: the merged particles are of step " + std::to_string(whole.lastStep) +
                ", the run's of step " + std::to_string(last));
  particles_->setPartition(ParticlePartition());
  particles_->restoreState(whole);
  // The checkpoints: this run's core (every piece's is the same), the whole run's particles.
  std::vector<Checkpoint> kept;
  std::size_t next = 0;
  for (Checkpoint &c : checkpoints_) {
    while (next < checkpoints.size() && checkpoints[next].step < c.step)
      ++next;
    if (next == checkpoints.size() || checkpoints[next].step != c.step)
      continue;
    c.particles = std::move(checkpoints[next].particles);
    kept.push_back(std::move(c));
  }
  checkpoints_.swap(kept);
}

std::vector<ParticleCheckpoint> TornadoSimulation::checkpointParticles() const {
  std::vector<ParticleCheckpoint> out;
  out.reserve(checkpoints_.size());
  for (const Checkpoint &c : checkpoints_)
    out.push_back({c.step, c.particles});
  return out;
}

FlowField TornadoSimulation::buildFlow(FlowFieldStorage &storage, double fieldTime) {
  FlowField f =
    makeFlowField(storage, core_, dynamics_.params(), scene_.funnel, profile_, fieldTime);
  // The particles' "biot_savart" swirl by the segment tree (theory.md §8.2; error bound and its
  // test: FunnelFlow.h, TestAcceleration).
  f.swirlTolerance = kSimulationSwirlTolerance;
  attachSuctionVortices(f, storage, suction_,
                        suctionDynamics_.empty() ? 0.0 : suctionDynamics_[0].params().circulation,
                        scene_.core.suctionCoreRadius * scene_.core.suctionCoreRadius);
  return f;
}

double TornadoSimulation::particleFieldTime(int spans) const {
  // The field's own time dependence (the profile's keyframes, the wind's, the turbulence's
  // phase) at the middle of the particle step: the step's RK2 midpoint stage then sees it at
  // its time, and the step is second order in time (theory.md §4.4, "The field over the step").
  return time() + 0.5 * dt_ * double(spans);
}

const FlowField &TornadoSimulation::flow() {
  if (!particles_)
    throw Error("funnel: a closed core (core.closed = true) has no funnel", "core.closed", "true");
  if (flowStep_ != step_) {
    flow_ = buildFlow(flowStorage_, time());
    flowStep_ = step_;
  }
  return flow_;
}

void TornadoSimulation::setCheckpointPolicy(int everyFrames, std::size_t budgetBytes) {
  checkpointEvery_ = std::max(1, everyFrames);
  checkpointBudget_ = budgetBytes;
  checkpoints_.clear();
}

void TornadoSimulation::saveCheckpoint() {
  if (checkpointBudget_ == 0 || solids_)
    return; // Bullet's state is not saved: a run with solids restarts from t = 0
  if (!checkpoints_.empty() && checkpoints_.back().step >= step_)
    return;
  Checkpoint c;
  c.step = step_;
  c.core = core_;
  c.frame = frame_;
  c.suction = suction_;
  if (particles_)
    c.particles = particles_->saveState();
  if (debris_)
    c.debris = debris_->saveState();
  checkpoints_.push_back(std::move(c));
  // Over budget: keep the checkpoints on a doubled interval only.
  while (checkpointBytes() > checkpointBudget_ && !checkpoints_.empty()) {
    checkpointEvery_ *= 2;
    const long interval = long(checkpointEvery_) * substeps_;
    std::vector<Checkpoint> kept;
    for (Checkpoint &k : checkpoints_)
      if (k.step % interval == 0)
        kept.push_back(std::move(k));
    checkpoints_.swap(kept);
  }
}

std::size_t TornadoSimulation::checkpointBytes() const {
  std::size_t bytes = 0;
  for (const Checkpoint &k : checkpoints_)
    bytes += k.bytes();
  return bytes;
}

void TornadoSimulation::restoreLatestCheckpoint(long beforeOrAt) {
  const Checkpoint *best = nullptr;
  for (const Checkpoint &k : checkpoints_)
    if (k.step <= beforeOrAt)
      best = &k;
  if (!best) {
    reset();
    return;
  }
  core_ = best->core;
  frame_ = best->frame;
  suction_ = best->suction;
  step_ = best->step;
  flowStep_ = -1;
  coreStepEnd_ = -1; // checkpoints lie on frames, where every core step ends
  pendingStep_ = -1; // and every particle step
  if (particles_)
    particles_->restoreState(best->particles);
  followTerrain();
  if (debris_)
    debris_->restoreState(best->debris);
}

bool TornadoSimulation::advanceTo(int frame, const Progress &progress,
                                  const FrameDone &frameDone) {
  frame = std::clamp(frame, 0, frameCount() - 1);
  const long target = long(frame) * substeps_;
  // Back in time, or forward past a checkpoint: start from the latest checkpoint before the
  // frame when it is later than the current state.
  if (target < step_)
    restoreLatestCheckpoint(target);
  else if (!checkpoints_.empty()) {
    const Checkpoint *best = nullptr;
    for (const Checkpoint &k : checkpoints_)
      if (k.step <= target && k.step > step_)
        best = &k;
    if (best)
      restoreLatestCheckpoint(best->step);
  }
  lastStartFrame_ = int(step_ / substeps_);
  const long first = step_;
  const long total = target - first;
  bool abort = false;
  while (step_ < target) {
    if (!abort && progress && !progress(double(step_ - first) / double(total)))
      abort = true;
    // A particle step in flight (pendingStep_) ends before an abort is honoured: the state
    // stays one of whole steps.
    if (abort && pendingStep_ < 0)
      return false;
    // The particles step every particleSteps_ core steps, cut at frames (theory.md §4,
    // "Particle steps sized by need"): a step at core step n spans the k core steps to the
    // next particle step, through the snapshot at n.
    const long inFrame = step_ % substeps_;
    const int spans = int(std::min<long>(particleSteps_, substeps_ - inFrame));
    if (particles_ && inFrame % particleSteps_ == 0 &&
        (particlesPerStep(scene_.particles) > 0 || particles_->count() > 0)) {
      if (spans > 1) {
        // Over several core steps the snapshot is carried with the core's motion (theory.md
        // §4.4), known once the core has reached the step's end: the snapshot and the core's
        // start are kept, the step taken by finishParticleStep.
        particleFlow_ = buildFlow(particleFlowStorage_, particleFieldTime(spans));
        pendingDomain_ = particleDomainOf(particleFlow_);
        pendingGround_ = dynamics_.params().ground;
        pendingTime_ = time();
        pendingStep_ = step_;
        pendingSpans_ = spans;
        coreStartPoints_ = core_.points;
        coupledRate(0, coreVelocity_);
      } else {
        // One core step: with the wind (the old stepping, bit for bit where the field does
        // not change in time).
        if (fieldVaries_) {
          particleFlow_ = buildFlow(particleFlowStorage_, particleFieldTime(1));
          pendingDomain_ = particleDomainOf(particleFlow_);
        }
        const FlowField &f = fieldVaries_ ? particleFlow_ : flow();
        const ParticleDomain domain = fieldVaries_ ? pendingDomain_ : particleDomain();
        if (sea_)
          particles_->setSea(&sea_->field(), time());
        if (moving_) // the seeds and the terrain pass on the surface at the step's end
          moving_->setTime(time() + dt_);
        particles_->stepSubstepped(f, step_, dt_, 1, dynamics_.params().ground, domain);
      }
    }
    if (debris_ || solids_) {
      const FlowFieldWind wind(flow());
      if (sea_)
        sea_->setTime(time() + dt_); // the debris ends the step on the water of its end
      if (moving_)
        moving_->setTime(time() + dt_);
      if (debris_)
        debris_->step(wind, *ground_, dt_);
      if (solids_)
        solids_->step(wind);
    }
    if (!replayCoreStep()) {
      try {
        advanceCores();
      } catch (const FilamentBlowUp &e) {
        throw Error(std::string(e.what()) + "; " + coreStepAdvice());
      }
      ++step_;
      followTerrain();
      frame_.carry(core_);
      recordCoreStep();
    }
    const auto advice = [this] { return coreStepAdvice(); };
    checkGrowth(core_, initialPoints_.size(), time(), advice);
    for (std::size_t k = 0; k < suction_.size(); ++k)
      checkGrowth(suction_[k], initialSuction_[k].points.size(), time(), advice);
    if (pendingStep_ >= 0 && step_ == pendingStep_ + pendingSpans_)
      finishParticleStep();
    if (step_ % (long(checkpointEvery_) * substeps_) == 0)
      saveCheckpoint();
    if (frameDone && step_ < target && step_ % substeps_ == 0 && !frameDone(currentFrame()))
      return false;
  }
  if (progress)
    progress(1.0);
  return true;
}

void TornadoSimulation::finishParticleStep() {
  const long n = pendingStep_;
  pendingStep_ = -1;
  const double H = dt_ * double(pendingSpans_);
  const FlowField &f = particleFlow_;
  // The carry (theory.md §4.4): per core vertex the rate u0 at the start and the cubic
  // d(τ) = u0 τ + c2 τ² + c3 τ³ through the vertex's displacement D over the step with the
  // rates u0, u1 at its ends: the rates the core step integrates, the smoothing's included
  // (without it the cubic's slopes disagree with D where the smoothing works, e.g. the first
  // vertex above an anchored base stretched by an updraft, and the particles there drift by
  // that difference whatever the step). A remeshed core (its vertices no longer the start's)
  // keeps the first-order carry (c2 = c3 = 0).
  const bool carried = f.nVertices == int(coreStartPoints_.size()) &&
                       coreVelocity_.size() == coreStartPoints_.size();
  const std::size_t nv = carried ? coreStartPoints_.size() : 0;
  coreCarry_.assign(std::size_t(kCoreCarryStride) * nv, 0.0);
  bool cubic = carried && core_.points.size() == nv && nv >= 2;
  if (cubic) {
    coupledRate(0, coreVelocityEnd_);
    // The same vertices: no vertex moved farther from the mean of its rates' path than a
    // tenth of the shortest segment (a merge and a split keep the count, not the vertices).
    double shortest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < nv; ++i)
      shortest = std::min(shortest, glm::length(coreStartPoints_[i + 1] - coreStartPoints_[i]));
    for (std::size_t i = 0; i < nv && cubic; ++i) {
      const Vec3 D = core_.points[i] - coreStartPoints_[i];
      cubic = glm::length(D - 0.5 * H * (coreVelocity_[i] + coreVelocityEnd_[i])) <=
              0.1 * shortest;
    }
  }
  // The tangent of the vertex chain at vertex i of `q` (central differences, one-sided at
  // the ends), for the core's rotation over the step.
  auto chainTangent = [&](const std::vector<Vec3> &q, std::size_t i) {
    const Vec3 d = q[std::min(i + 1, nv - 1)] - q[i > 0 ? i - 1 : 0];
    const double l = glm::length(d);
    return l > 0.0 ? d / l : Vec3(0.0);
  };
  for (std::size_t i = 0; i < nv; ++i) {
    double *c = &coreCarry_[std::size_t(kCoreCarryStride) * i];
    const Vec3 u0 = coreVelocity_[i];
    c[0] = u0.x;
    c[1] = u0.y;
    c[2] = u0.z;
    if (!cubic)
      continue;
    const Vec3 D = core_.points[i] - coreStartPoints_[i], u1 = coreVelocityEnd_[i];
    const Vec3 c2 = 3.0 * D / (H * H) - (2.0 * u0 + u1) / H;
    const Vec3 c3 = (u0 + u1) / (H * H) - 2.0 * D / (H * H * H);
    c[3] = c2.x;
    c[4] = c2.y;
    c[5] = c2.z;
    c[6] = c3.x;
    c[7] = c3.y;
    c[8] = c3.z;
    // The rotation that takes the start's tangent to the end's, at a constant rate.
    const Vec3 t0 = chainTangent(coreStartPoints_, i), t1 = chainTangent(core_.points, i);
    const Vec3 axis = glm::cross(t0, t1);
    const double sine = glm::length(axis), angle = std::atan2(sine, glm::dot(t0, t1));
    const Vec3 omega = sine > 0.0 ? axis * (angle / (sine * H)) : Vec3(0.0);
    c[9] = omega.x;
    c[10] = omega.y;
    c[11] = omega.z;
  }
  holdSuctionAtMiddle(H);
  if (sea_)
    particles_->setSea(&sea_->field(), pendingTime_);
  if (moving_) // the seeds and the terrain pass on the surface at the step's end (now)
    moving_->setTime(pendingTime_ + H);
  particles_->stepSubstepped(f, n, H, pendingSpans_, pendingGround_, pendingDomain_,
                             carried ? coreCarry_.data() : nullptr);
}

void TornadoSimulation::holdSuctionAtMiddle(double H) {
  // The suction vortices over the step (theory.md §4.4, "The field over the step"): held at
  // the step's middle, S(0) + (S(H) − S(0))/2 (second order), in the frame of the snapshot,
  // which is carried with the main core: taken to the snapshot as a particle's sample at
  // τ = H/2 is (coreCarryAt, coreCarryPoint: less the main core's displacement d(H/2), turned
  // back by its rotation), with the carry at the main core's start vertex nearest to S(0).
  // A vortex whose vertices changed is held at the start.
  std::vector<double> &held = particleFlowStorage_.suctionVertices;
  const std::vector<int> &start = particleFlowStorage_.suctionStart;
  if (suction_.empty() || start.size() != suction_.size() + 1)
    return;
  const FlowField &f = particleFlow_;
  const bool carried = f.nVertices > 0 && f.nVertices == int(coreStartPoints_.size()) &&
                       coreCarry_.size() == std::size_t(kCoreCarryStride) * coreStartPoints_.size();
  const double tau = 0.5 * H;
  for (std::size_t k = 0; k < suction_.size(); ++k) {
    const std::vector<Vec3> &end = suction_[k].points;
    if (std::size_t(start[k + 1] - start[k]) != end.size())
      continue;
    for (std::size_t i = 0; i < end.size(); ++i) {
      double *q = &held[3 * std::size_t(start[k] + int(i))];
      const Vec3 s0(q[0], q[1], q[2]), middle = 0.5 * (s0 + end[i]);
      q[0] = middle.x;
      q[1] = middle.y;
      q[2] = middle.z;
      if (!carried)
        continue;
      double u[3], c[9], center[3];
      coreCarryAt(f, coreCarry_.data(), f.arcLength[nearestVertex(coreStartPoints_, s0)], u, c,
                  center);
      for (int a = 0; a < 3; ++a)
        q[a] -= tau * u[a];
      coreCarryPoint(c, center, tau, q);
    }
  }
}

std::vector<Vec3> TornadoSimulation::coreVelocity() {
  std::vector<Vec3> v;
  coupledVelocity(0, v);
  return v;
}

std::vector<Vec3> TornadoSimulation::suctionVelocity(std::size_t k) {
  std::vector<Vec3> v;
  if (k < suction_.size())
    coupledVelocity(k + 1, v);
  return v;
}

FilamentGeometry TornadoSimulation::suctionGeometry(std::size_t k) const {
  if (k >= suction_.size())
    return {};
  return filamentGeometry(suction_[k], suctionDynamics_[k]);
}

void TornadoSimulation::coupledVelocity(std::size_t k, std::vector<Vec3> &out) {
  FilamentDynamics &d = k == 0 ? dynamics_ : suctionDynamics_[k - 1];
  const Filament &f = k == 0 ? core_ : suction_[k - 1];
  d.velocity(f, f.points, out, time());
  if (k > 0 && parentFlow_) {
    // The core carries the suction vortices in its flow (theory.md §2.8), as stepCoupled does.
    std::vector<Vec3> own;
    dynamics_.velocity(core_, core_.points, own, time());
    dynamics_.ownVelocity(core_, own, time(), ownVelocity_);
    parentFlow_->prepare(core_, core_.points, dynamics_.params(), ownVelocity_, time());
    d.addFlowVelocity(f, f.points, *parentFlow_, out);
  }
  for (std::size_t j = 0; j <= suction_.size(); ++j) {
    if (j == k || (j == 0 && parentFlow_))
      continue;
    const Filament &source = j == 0 ? core_ : suction_[j - 1];
    const FilamentParams &sp = j == 0 ? dynamics_.params() : suctionDynamics_[j - 1].params();
    d.addInducedVelocity(f, f.points, source.points, source.closed, sp.circulation, sp.delta2(),
                         out);
  }
}

void TornadoSimulation::coupledRate(std::size_t k, std::vector<Vec3> &out) {
  coupledVelocity(k, out);
  FilamentDynamics &d = k == 0 ? dynamics_ : suctionDynamics_[k - 1];
  const Filament &f = k == 0 ? core_ : suction_[k - 1];
  d.addSmoothing(f, f.points, out);
}

void TornadoSimulation::setCoreStepLimit(int maxSubsteps) {
  coreStepLimit_ = std::max(0, maxSubsteps);
  checkpoints_.clear();
  reset();
}

void TornadoSimulation::gatherCoupled() {
  coupledDynamics_.assign(1, &dynamics_);
  coupledFilaments_.assign(1, &core_);
  for (std::size_t k = 0; k < suction_.size(); ++k) {
    coupledDynamics_.push_back(&suctionDynamics_[k]);
    coupledFilaments_.push_back(&suction_[k]);
  }
}

int TornadoSimulation::chooseCoreSubsteps() {
  coreStableStep_ = -1.0; // (not measured where the step is always time.dt)
  if (coreStepLimit_ == 1 || substeps_ == 1)
    return 1;
  gatherCoupled();
  const double bound =
    kCoreStepSafety * FilamentDynamics::stableStepCoupled(coupledDynamics_.data(),
                                                          coupledFilaments_.data(),
                                                          coupledDynamics_.size());
  coreStableStep_ = bound; // for coreStepAdvice
  const long inFrame = step_ % substeps_;
  int best = 1;
  for (int m = 2; m <= substeps_; ++m)
    if (substeps_ % m == 0 && inFrame % m == 0 && double(m) * dt_ <= bound &&
        (coreStepLimit_ == 0 || m <= coreStepLimit_))
      best = m;
  return best;
}

void TornadoSimulation::coupledRates(const std::vector<std::vector<Vec3>> &pts, double t,
                                     std::vector<std::vector<Vec3>> &out) {
  out.resize(pts.size());
  const bool carried = parentFlow_ && pts.size() > 1;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    FilamentDynamics &d = k == 0 ? dynamics_ : suctionDynamics_[k - 1];
    const Filament &f = k == 0 ? core_ : suction_[k - 1];
    d.velocity(f, pts[k], out[k], t);
    if (k == 0 && carried) {
      // The core's flow from its points and own velocity, as stepCoupled prepares it at a stage.
      dynamics_.ownVelocity(core_, out[0], t, ownVelocity_);
      parentFlow_->prepare(core_, pts[0], dynamics_.params(), ownVelocity_, t);
    }
    d.addSmoothing(f, pts[k], out[k]);
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if (j == k)
        continue;
      if (j == 0 && carried) {
        d.addFlowVelocity(f, pts[k], *parentFlow_, out[k]);
        continue;
      }
      const Filament &source = j == 0 ? core_ : suction_[j - 1];
      const FilamentParams &sp = j == 0 ? dynamics_.params() : suctionDynamics_[j - 1].params();
      d.addInducedVelocity(f, pts[k], pts[j], source.closed, sp.circulation, sp.delta2(),
                           out[k]);
    }
  }
}

void TornadoSimulation::advanceCores() {
  const std::size_t count = 1 + suction_.size();
  auto filament = [&](std::size_t k) -> Filament & { return k == 0 ? core_ : suction_[k - 1]; };
  if (coreStepEnd_ <= step_) {
    coreStepEnd_ = -1;
    coreSubsteps_ = chooseCoreSubsteps();
    ++coreStepCount_;
    if (coreSubsteps_ == 1) {
      stepCores(); // the stepping of one time.dt, as before
      return;
    }
    // A core step of m · time.dt (theory.md §2.4): RK4 from the state now, on its own
    // vertices (the remeshing waits for the end), the rates at both ends for the Hermite
    // interpolation of the instants in between.
    const double h = double(coreSubsteps_) * dt_;
    const double t0 = time();
    coreP0_.resize(count);
    coreV0_.resize(count);
    coreP1_.resize(count);
    coreEnd_.resize(count);
    for (std::size_t k = 0; k < count; ++k)
      coreP0_[k] = filament(k).points;
    gatherCoupled();
    FilamentDynamics::stepCoupled(coupledDynamics_.data(), coupledFilaments_.data(), count, h,
                                  t0, parentFlow_.get(), false);
    for (std::size_t k = 0; k < count; ++k) {
      coreV0_[k] = coupledDynamics_[k]->startRate();
      coreP1_[k] = filament(k).points;
    }
    coupledRates(coreP1_, t0 + h, coreV1_);
    for (std::size_t k = 0; k < count; ++k) {
      coreEnd_[k] = filament(k);
      coupledDynamics_[k]->remesh(coreEnd_[k]);
    }
    coreStepStart_ = step_;
    coreStepEnd_ = step_ + coreSubsteps_;
  }
  if (step_ + 1 == coreStepEnd_) {
    for (std::size_t k = 0; k < count; ++k)
      filament(k).points = coreEnd_[k].points;
    coreStepEnd_ = -1;
    return;
  }
  // An instant inside the step: q(θ) = h00 q0 + h10 h v0 + h01 q1 + h11 h v1, θ = n/m; the
  // anchored ends on the ground (the interpolant of two points on it with tangential rates
  // lies on it up to round-off).
  const int m = coreSubsteps_;
  const double theta = double(step_ + 1 - coreStepStart_) / double(m);
  const double h = double(m) * dt_;
  const double t2 = theta * theta, t3 = t2 * theta;
  const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0, h10 = (t3 - 2.0 * t2 + theta) * h;
  const double h01 = -2.0 * t3 + 3.0 * t2, h11 = (t3 - t2) * h;
  for (std::size_t k = 0; k < count; ++k) {
    Filament &f = filament(k);
    const std::vector<Vec3> &q0 = coreP0_[k], &q1 = coreP1_[k], &v0 = coreV0_[k],
                            &v1 = coreV1_[k];
    f.points.resize(q0.size());
    for (std::size_t i = 0; i < q0.size(); ++i)
      f.points[i] = h00 * q0[i] + h10 * v0[i] + h01 * q1[i] + h11 * v1[i];
    const FilamentParams &p = (k == 0 ? dynamics_ : suctionDynamics_[k - 1]).params();
    if (!f.closed && p.hasGround && !f.points.empty()) {
      if (f.baseAnchored)
        f.points.front() = p.ground.project(f.points.front());
      if (f.topAnchored)
        f.points.back() = p.ground.project(f.points.back());
    }
  }
}

std::string TornadoSimulation::coreStepAdvice() const {
  const std::string levers = "lower core.circulation or core.segments, or raise "
                             "core.core_radius_fraction (both lengthen the segments and soften "
                             "the core), or start the core farther from the ground";
  if (!(coreStableStep_ > 0.0))
    return "reduce time.dt, or " + levers;
  const double step = double(coreSubsteps_) * dt_;
  if (coreSubsteps_ == 1 && dt_ > coreStableStep_) {
    // The bound rounded down to three digits: a time.dt of at most that is within it.
    const double unit = std::pow(10.0, std::floor(std::log10(coreStableStep_)) - 2.0);
    const std::string most = formatRounded(std::floor(coreStableStep_ / unit) * unit, 3);
    return "its step, time.dt = " + formatNumber(dt_) + " s, is above the core's stable step, " +
           most + " s there (Documentation/theory.md, \"The core's own step\"): set time.dt " +
           "to at most " + most + " s (time.frame_interval a multiple of it), or " + levers;
  }
  return "its last step (" + formatRounded(step, 3) + " s) was within the core's stable step (" +
         formatRounded(coreStableStep_, 3) +
         " s), which the core's own step keeps to, so a smaller time.dt does not help: " + levers;
}

void TornadoSimulation::stepCores() {
  if (suction_.empty()) {
    dynamics_.step(core_, dt_, time());
    return;
  }
  gatherCoupled();
  FilamentDynamics::stepCoupled(coupledDynamics_.data(), coupledFilaments_.data(),
                                coupledDynamics_.size(), dt_, time(), parentFlow_.get());
}

} // namespace tf
