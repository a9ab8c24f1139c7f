// TwisterForge engine: the particles (theory.md §4). The rules and their order are in Particles.h.
#include "Particles/Particles.h"

#include "Funnel/CoreCurve.h"
#include "CounterRandom.h"
#include "Error.h"
#include "Format.h"
#include "Funnel/FunnelFlow.h"
#include "Particles/ParticleFire.h"
#include "Terrain/TerrainCollision.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

namespace tf {

namespace {

/// Round-off allowance of the lifetime test, as a fraction of dt (Particles.h, rule 1a).
constexpr double kAgeTolerance = 1e-3;
/// Thresholds tried per round of the cap's id search in a partitioned run (one global sum of
/// this many counts a round: log base kSearchWays + 1 of the id range rounds).
constexpr int kSearchWays = 16;

/// The offset, within the ids [firstId, firstId + m) of one step, of the first id that piece
/// `piece` of `pieces` owns (ParticleId mod pieces == piece).
std::size_t firstOwnedOffset(std::int64_t firstId, int piece, int pieces) {
  return std::size_t(((std::int64_t(piece) - firstId % pieces) % pieces + pieces) % pieces);
}

/// Which of a step's seed indices i in [0, coreSteps · P) are seeded (Particles.h, rule 2): the
/// first seeded[k] of each kind k in index order, the kind of i mod P given by the per-step
/// counts (ParticleSettings.h particleKindOfIndex: dust, condensation, flame, smoke).
struct SeedLayout {
  std::int64_t all = 0;                           // P
  std::int64_t per[kParticleKinds] = {0, 0, 0, 0}; // seeds per core step of each kind
  std::size_t seeded[kParticleKinds] = {0, 0, 0, 0};
  SeedLayout(const ParticleSettings &s, int coreSteps, const std::size_t cap[kParticleKinds]) {
    all = particlesPerStep(s);
    particlesPerStepOfKinds(s, per);
    for (int k = 0; k < kParticleKinds; ++k)
      seeded[k] = std::min(std::size_t(per[k]) * std::size_t(coreSteps), cap[k]);
  }
  /// The kind of index r = i mod P, and r's offset within its kind's block of the step.
  int kindOfIndex(std::int64_t r, std::int64_t &offset) const {
    int k = 0;
    while (k + 1 < kParticleKinds && r >= per[k]) {
      r -= per[k];
      ++k;
    }
    offset = r;
    return k;
  }
  ParticleKind kindOf(std::size_t i) const {
    std::int64_t offset;
    return ParticleKind(kindOfIndex(std::int64_t(i) % all, offset));
  }
  /// Whether index i is seeded: its rank within its kind is below that kind's seed count.
  bool seeds(std::size_t i) const {
    const std::int64_t block = std::int64_t(i) / all, r = std::int64_t(i) % all;
    std::int64_t offset;
    const int k = kindOfIndex(r, offset);
    return std::size_t(block * per[k] + offset) < seeded[k];
  }
  std::size_t total() const { return seeded[0] + seeded[1] + seeded[2] + seeded[3]; }
  /// The indices the loop of rule 2 runs over: [0, end).
  std::size_t end(int coreSteps) const { return std::size_t(all) * std::size_t(coreSteps); }
};

/// How many of a step's seeds (SeedLayout) piece `piece` of `pieces` owns.
std::size_t ownedCount(std::int64_t firstId, const SeedLayout &layout, int coreSteps, int piece,
                       int pieces) {
  const std::size_t end = layout.end(coreSteps), stride = std::size_t(pieces);
  const std::size_t i0 = firstOwnedOffset(firstId, piece, pieces);
  if (layout.total() == end) // every index seeded: the closed form
    return i0 < end ? (end - 1 - i0) / stride + 1 : 0;
  std::size_t n = 0;
  for (std::size_t i = i0; i < end; i += stride)
    n += layout.seeds(i) ? 1 : 0;
  return n;
}

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }

/// f(z) of the snapshot's profile table (FunnelFlow.h: cubic Hermite, constant outside).
double profileRadiusAt(const FlowField &f, double z) {
  double r, slope;
  profileAt(f, z, r, slope);
  return r;
}

Vec3 vertex(const double *p, int i) { return Vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]); }

/// Two unit vectors completing the unit vector n to a right-handed orthonormal basis
/// (Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin, "Building an orthonormal
/// basis, revisited", JCGT 6(1), 2017): branch-free, exact for n = ±z.
void orthonormalBasis(const Vec3 &n, Vec3 &e1, Vec3 &e2) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  e1 = Vec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
  e2 = Vec3(b, sign + n.y * n.y * a, -n.y);
}

Vec3 groundPointOfCore(const FlowField &flow, const GroundPlane &ground) {
  return ground.project(vertex(flow.core, 0));
}

} // namespace

ParticleDomain defaultParticleDomain(const FlowField &flow, const GroundPlane &ground) {
  if (flow.nVertices < 1 || !flow.core)
    throw Error("particles: the flow snapshot has no core to place the domain around");
  const Vec3 g0 = groundPointOfCore(flow, ground);
  double reach = 0.0, height = 0.0, fMax = 0.0;
  for (int i = 0; i < flow.nVertices; ++i) {
    const Vec3 d = vertex(flow.core, i) - g0;
    const double h = glm::dot(d, ground.normal);
    reach = std::max(reach, glm::length(d - h * ground.normal));
    height = std::max(height, h);
  }
  for (int k = 0; k < flow.nProfile; ++k)
    fMax = std::max(fMax, flow.profileRadius[k]);
  ParticleDomain domain;
  domain.radius = reach + 2.0 * fMax;
  domain.top = height + fMax;
  return domain;
}

ParticleSystem::ParticleSystem(const ParticleSettings &settings, ParticleFlowKernels kernels)
    : settings_(settings), kernels_(kernels) {
  // The settings are those validateScene() accepts (Scene/SceneKeys.h): not checked again.
  if (!kernels.advect || !kernels.evaluate)
    throw Error("particles: no advection kernels given");
  execution_.executor = selectParticleExecutor(settings.device);
  std::int64_t caps[kParticleKinds];
  particleCapsOfKinds(settings, caps);
  capacity_ = 0;
  for (int k = 0; k < kParticleKinds; ++k) {
    kindCap_[k] = std::size_t(caps[k]);
    capacity_ += kindCap_[k];
  }
  reserved_ = capacity_;
  fire_ = fireEnabled(settings);
  for (std::vector<double> *v : {&x_, &y_, &z_, &age_})
    v->reserve(capacity_);
  id_.reserve(capacity_);
  if (fire_) {
    theta0_.reserve(capacity_);
    flame0_.reserve(capacity_);
  }
  hints_.reserve(capacity_);
  device_.attach(x_.data(), y_.data(), z_.data(), capacity_, execution_.executor,
                 hints_.data());
}

ParticleSystem::~ParticleSystem() = default;

void ParticleSystem::setPartition(const ParticlePartition &partition) {
  if (partition.pieces < 1 || partition.piece < 0 || partition.piece >= partition.pieces)
    throw Error("particles: piece " + std::to_string(partition.piece) + " of " +
                std::to_string(partition.pieces) + ": the piece must be in [0, pieces)");
  if (partition.pieces > 1 && !partition.sum)
    throw Error("particles: a run split over " + std::to_string(partition.pieces) +
                " pieces needs a global sum (the particle cap counts all pieces)");
  partition_ = partition;
  reset();
  // Only this piece's share of the cap (Documentation/parallel.md, "Memory").
  const std::size_t share = partition.reserve > 0 ? std::min(partition.reserve, capacity_)
                                                  : pieceReserve(capacity_, partition.pieces);
  if (share != reserved_ || (partition.pieces > 1 && oldestIds_.capacity() < share))
    reserveStorage(share);
}

ParticleState mergePieceStates(const std::vector<const ParticleState *> &pieces) {
  ParticleState whole;
  if (pieces.empty())
    return whole;
  whole.lastStep = pieces.front()->lastStep;
  std::size_t n = 0;
  bool fire = false, segments = true; // (the hints' segments: when every piece keeps them)
  for (const ParticleState *p : pieces) {
    if (p->lastStep != whole.lastStep)
      throw Error("particles: pieces of different steps (" + std::to_string(p->lastStep) +
                  " and " + std::to_string(whole.lastStep) + ") cannot be merged");
    n += p->id.size();
    fire = fire || !p->theta0.empty();
    segments = segments && p->segment.size() == p->id.size();
  }
  // (piece, index) of every particle, ordered by id: each piece is in id order already, so
  // a stable sort of the concatenation is a merge.
  std::vector<std::pair<std::int64_t, std::pair<std::uint32_t, std::uint32_t>>> order;
  order.reserve(n);
  for (std::size_t k = 0; k < pieces.size(); ++k)
    for (std::size_t i = 0; i < pieces[k]->id.size(); ++i)
      order.push_back({pieces[k]->id[i], {std::uint32_t(k), std::uint32_t(i)}});
  std::sort(order.begin(), order.end());
  for (auto &v : {&whole.x, &whole.y, &whole.z, &whole.age})
    v->reserve(n);
  whole.id.reserve(n);
  for (std::size_t j = 0; j < n; ++j) {
    if (j > 0 && order[j].first == order[j - 1].first)
      throw Error("particles: particle " + std::to_string(order[j].first) +
                  " is in two pieces: the pieces cannot be merged");
    const ParticleState &p = *pieces[order[j].second.first];
    const std::size_t i = order[j].second.second;
    whole.x.push_back(p.x[i]);
    whole.y.push_back(p.y[i]);
    whole.z.push_back(p.z[i]);
    whole.age.push_back(p.age[i]);
    whole.id.push_back(p.id[i]);
    if (fire) { // (a fire's every state carries the scalars of all its particles)
      whole.theta0.push_back(p.theta0[i]);
      whole.flame0.push_back(p.flame0[i]);
    }
    if (segments)
      whole.segment.push_back(p.segment[i]);
  }
  return whole;
}

std::vector<ParticleCheckpoint>
mergePieceCheckpoints(const std::vector<const std::vector<ParticleCheckpoint> *> &pieces) {
  std::vector<ParticleCheckpoint> whole;
  if (pieces.empty())
    return whole;
  std::vector<std::size_t> at(pieces.size(), 0); // each piece's next checkpoint
  for (const ParticleCheckpoint &first : *pieces.front()) {
    std::vector<const ParticleState *> states;
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      const std::vector<ParticleCheckpoint> &piece = *pieces[k];
      while (at[k] < piece.size() && piece[at[k]].step < first.step)
        ++at[k];
      if (at[k] == piece.size() || piece[at[k]].step != first.step)
        break;
      states.push_back(&piece[at[k]].particles);
    }
    if (states.size() == pieces.size())
      whole.push_back({first.step, mergePieceStates(states)});
  }
  return whole;
}

std::size_t pieceReserve(std::size_t cap, int pieces) {
  if (pieces <= 1)
    return cap;
  const std::size_t share = (cap + std::size_t(pieces) - 1) / std::size_t(pieces);
  return std::min(cap, share + share / 8 + 1024);
}

void ParticleSystem::reserveStorage(std::size_t n) {
  auto regrow = [n](auto &v) {
    std::remove_reference_t<decltype(v)> w;
    w.reserve(n);
    w.assign(v.begin(), v.end());
    v.swap(w);
  };
  for (std::vector<double> *v : {&x_, &y_, &z_, &age_})
    regrow(*v);
  regrow(id_);
  if (fire_) {
    regrow(theta0_);
    regrow(flame0_);
  }
  if (!terrain_)
    regrow(hints_);
  else
    for (std::vector<double> *v : {&x0_, &y0_, &z0_})
      regrow(*v);
  if (partition_.pieces > 1)
    regrow(oldestIds_);
  reserved_ = n;
  device_.attach(x_.data(), y_.data(), z_.data(), reserved_, execution_.executor,
                 hints_.capacity() > 0 ? hints_.data() : nullptr);
}

template <class Keep>
std::size_t ParticleSystem::dropForCap(int kind, std::size_t survivors, std::size_t m,
                                       std::int64_t step, const Keep &keep) {
  const std::size_t kindCap = kindCap_[kind];
  if (partition_.pieces == 1)
    return survivors + m > kindCap ? survivors + m - kindCap : 0;
  // The kind's cap over all pieces. Below it (the bound says so) no piece needs to ask the
  // others.
  const std::int64_t cap = std::int64_t(kindCap), mAll = std::int64_t(m);
  std::int64_t &bound = globalBound_[kind];
  if (mAll == 0)
    return 0; // nothing seeded: the global count cannot grow past the cap
  if (bound + mAll <= cap) {
    bound += mAll;
    return 0;
  }
  std::int64_t all = std::int64_t(survivors);
  partition_.sum(&all, 1);
  const std::int64_t drop = all + mAll > cap ? all + mAll - cap : 0;
  bound = all + mAll - drop;
  if (drop == 0)
    return 0;
  // The `drop` smallest ids of the union: the smallest T with #{survivor ids < T} = drop
  // (ids are distinct, so that count grows by at most one per unit of T). Only this piece's
  // `drop` oldest survivors can be among them; they are in id order.
  oldestIds_.clear();
  for (std::size_t i = 0, n = count(); i < n && std::int64_t(oldestIds_.size()) < drop; ++i)
    if (keep(i))
      oldestIds_.push_back(id_[i]);
  auto below = [&](std::int64_t t) {
    return std::int64_t(std::lower_bound(oldestIds_.begin(), oldestIds_.end(), t) -
                        oldestIds_.begin());
  };
  // Invariant: #{ids < lo} < drop <= #{ids < hi}; every id is below this step's first.
  std::int64_t lo = 0, hi = step * particlesPerStep(settings_);
  std::int64_t thresholds[kSearchWays], counts[kSearchWays];
  while (hi - lo > 1) {
    for (int k = 0; k < kSearchWays; ++k) {
      thresholds[k] = lo + std::max<std::int64_t>(1, (hi - lo) * (k + 1) / (kSearchWays + 1));
      thresholds[k] = std::min(thresholds[k], hi - 1);
      counts[k] = below(thresholds[k]);
    }
    partition_.sum(counts, kSearchWays);
    std::int64_t newLo = lo, newHi = hi;
    for (int k = 0; k < kSearchWays; ++k) {
      if (counts[k] < drop)
        newLo = std::max(newLo, thresholds[k]);
      else
        newHi = std::min(newHi, thresholds[k]);
    }
    lo = newLo;
    hi = newHi;
  }
  return std::size_t(below(hi));
}

void ParticleSystem::setExecution(const ParticleExecution &execution) {
  execution_ = execution;
  device_.attach(x_.data(), y_.data(), z_.data(), reserved_, execution_.executor);
  device_.push(0, count());
}

void ParticleSystem::reset() {
  x_.clear();
  y_.clear();
  z_.clear();
  age_.clear();
  id_.clear();
  theta0_.clear();
  flame0_.clear();
  hints_.clear();
  motion_.reset();
  stats_ = ParticleStepStats();
  lastStep_ = -1;
  for (std::int64_t &bound : globalBound_)
    bound = 0;
}

ParticleState ParticleSystem::saveState() const {
  ParticleState s;
  s.x = x_;
  s.y = y_;
  s.z = z_;
  s.age = age_;
  s.id = id_;
  s.theta0 = theta0_;
  s.flame0 = flame0_;
  if (hintsKept()) {
    s.segment.resize(count());
    for (std::size_t i = 0; i < s.segment.size(); ++i)
      s.segment[i] = hints_[i].segment;
  }
  s.lastStep = lastStep_;
  return s;
}

void ParticleSystem::restoreState(const ParticleState &state) {
  const std::size_t n = state.x.size();
  if (n > capacity_ || state.y.size() != n || state.z.size() != n || state.age.size() != n ||
      state.id.size() != n || (state.segment.size() != n && !state.segment.empty()) ||
      (fire_ && (state.theta0.size() != n || state.flame0.size() != n)))
    throw Error("particles: a checkpoint of " + std::to_string(n) +
                " particles does not fit this system (cap " + std::to_string(capacity_) + ")");
  if (n > reserved_) // a piece's share outgrown (partitioned runs): storage for the state
    reserveStorage(n);
  // assign() within the reserved capacity: the data pointers do not change.
  x_.assign(state.x.begin(), state.x.end());
  y_.assign(state.y.begin(), state.y.end());
  z_.assign(state.z.begin(), state.z.end());
  age_.assign(state.age.begin(), state.age.end());
  id_.assign(state.id.begin(), state.id.end());
  if (fire_) {
    theta0_.assign(state.theta0.begin(), state.theta0.end());
    flame0_.assign(state.flame0.begin(), state.flame0.end());
  }
  if (!terrain_) { // the hints' segments are state (theory.md §4.4), their bounds are not
    hints_.assign(n, ParticleHint());
    if (state.segment.size() == n)
      for (std::size_t i = 0; i < n; ++i)
        hints_[i].segment = state.segment[i];
  }
  motion_.reset();
  lastStep_ = state.lastStep;
  stats_ = ParticleStepStats();
  for (int k = 0; k < kParticleKinds; ++k) // unknown: the next step asks the other pieces
    globalBound_[k] = std::int64_t(kindCap_[k]);
  if (device_.resident() && n > 0)
    device_.push(0, n);
}

std::size_t ParticleSystem::count(ParticleKind kind) const {
  std::size_t n = 0;
  for (std::int64_t id : id_)
    n += particleKindOfId(id, settings_) == kind ? 1 : 0;
  return n;
}

std::size_t ParticleSystem::stateBytes() const {
  return x_.capacity() * sizeof(double) + y_.capacity() * sizeof(double) +
         z_.capacity() * sizeof(double) + age_.capacity() * sizeof(double) +
         id_.capacity() * sizeof(std::int64_t) + hints_.capacity() * sizeof(ParticleHint) +
         (theta0_.capacity() + flame0_.capacity()) * sizeof(float);
}

void ParticleSystem::step(const FlowField &flow, std::int64_t step, double dt,
                          const GroundPlane &ground, const ParticleDomain &domain) {
  stepImpl(flow, step, dt, 1, false, ground, domain, nullptr);
}

void ParticleSystem::stepSubstepped(const FlowField &flow, std::int64_t step, double dt,
                                    int coreSteps, const GroundPlane &ground,
                                    const ParticleDomain &domain, const double *coreCarry) {
  if (coreSteps < 1)
    throw Error("particles: a particle step spans at least one core step, got " +
                std::to_string(coreSteps));
  stepImpl(flow, step, dt, coreSteps, true, ground, domain, coreCarry);
}

void ParticleSystem::stepImpl(const FlowField &flow, std::int64_t step, double dt,
                              int coreSteps, bool substepped, const GroundPlane &ground,
                              const ParticleDomain &domain, const double *coreCarry) {
  if (step < 0 || step <= lastStep_)
    throw Error("particles: step index " + std::to_string(step) +
                " must be >= 0 and larger than the previous one (" +
                std::to_string(lastStep_) + "); reset() to start again");
  if (!finitePositive(dt))
    throw Error("particles: the particle substep dt = " + formatNumber(dt) + " must be > 0");
  if (!finitePositive(domain.radius) || !finitePositive(domain.top) ||
      !(domain.groundTolerance >= 0.0))
    throw Error("particles: the domain needs radius > 0, top > 0 and groundTolerance >= 0");
  if (!(std::abs(glm::length(ground.normal) - 1.0) <= 1e-9))
    throw Error("particles: the ground plane's normal must be a unit vector");
  if (flow.nVertices < 2 || !flow.core || !flow.arcLength)
    throw Error("particles: the flow snapshot has no core (needs >= 2 vertices)");
  // New particles this step (all pieces), per kind: at most the kind's cap.
  const SeedLayout layout(settings_, coreSteps, kindCap_);
  const std::size_t m = layout.total();
  if (m > 0 && (flow.nProfile < 1 || !flow.profileRadius || !flow.profileSlope))
    throw Error("particles: the flow snapshot has no profile to seed in");
  stats_ = ParticleStepStats();

  // 1. Removal, in one stable pass. Pass a counts the survivors of 1a and 1b, so that 1c
  // knows how many of the oldest survivors to drop; pass b compacts.
  const Vec3 g0 = groundPointOfCore(flow, ground);
  const Vec3 normal = ground.normal;
  double ageLimit[kParticleKinds];
  particleLifetimesOfKinds(settings_, ageLimit);
  for (double &limit : ageLimit)
    limit += kAgeTolerance * dt;
  const double radius2 = domain.radius * domain.radius;
  const double below = -domain.groundTolerance;
  const std::size_t n0 = count();
  enum Fate { Keep, Expired, Outside, NonFinite };
  auto fate = [&](std::size_t i) {
    if (age_[i] + dt > ageLimit[int(kind(i))])
      return Expired;
    const Vec3 d(x_[i] - g0.x, y_[i] - g0.y, z_[i] - g0.z);
    const double h = glm::dot(d, normal);
    const Vec3 horizontal = d - h * normal;
    if (h >= below && h <= domain.top && glm::dot(horizontal, horizontal) <= radius2)
      return Keep;
    return std::isfinite(x_[i]) && std::isfinite(y_[i]) && std::isfinite(z_[i]) ? Outside
                                                                                  : NonFinite;
  };
  // Pass a: integer counts only, so the thread count cannot change the result.
  const std::int64_t count0 = std::int64_t(n0);
  std::size_t survivors = 0, dustSurvivors = 0, flameSurvivors = 0, smokeSurvivors = 0,
              expired = 0, outside = 0, nonFinite = 0, firstRemoved = n0;
  const int threads = particleThreadCount(execution_);
  const bool hinted = terrain_ == nullptr; // the persistent hints (setTerrain)
#pragma omp parallel for schedule(static) num_threads(threads) if (count0 > 4096)            \
    reduction(+ : survivors, dustSurvivors, flameSurvivors, smokeSurvivors, expired, outside,    \
              nonFinite) reduction(min : firstRemoved)
  for (std::int64_t i = 0; i < count0; ++i) {
    switch (fate(std::size_t(i))) {
    case Keep: {
      ++survivors;
      const ParticleKind k = kind(std::size_t(i));
      dustSurvivors += k == ParticleKind::Dust ? 1 : 0;
      flameSurvivors += k == ParticleKind::Flame ? 1 : 0;
      smokeSurvivors += k == ParticleKind::Smoke ? 1 : 0;
      continue;
    }
    case Expired:
      ++expired;
      break;
    case NonFinite:
      ++nonFinite;
      break;
    case Outside:
      ++outside;
      break;
    }
    firstRemoved = std::min(firstRemoved, std::size_t(i));
  }
  stats_.expired = expired;
  stats_.leftDomain = outside + nonFinite;
  stats_.nonFinite = nonFinite;
  // 1c per kind, dust, condensation, flame, smoke (every piece makes the same calls in this
  // order).
  const std::size_t survivorsOf[kParticleKinds] = {
      dustSurvivors, survivors - dustSurvivors - flameSurvivors - smokeSurvivors, flameSurvivors,
      smokeSurvivors};
  std::size_t dropOf[kParticleKinds];
  for (int k = 0; k < kParticleKinds; ++k)
    dropOf[k] = dropForCap(k, survivorsOf[k], layout.seeded[k], step, [&](std::size_t i) {
      return int(kind(i)) == k && fate(i) == Keep;
    });
  const std::size_t drop = dropOf[0] + dropOf[1] + dropOf[2] + dropOf[3];
  lastStep_ = step;
  stats_.dropped = drop;
  // Pass b: stable compaction, from the first particle that goes (nothing moves before it).
  std::size_t kept = n0;
  const std::size_t firstMoved = drop > 0 ? 0 : firstRemoved;
  if (firstMoved < n0) {
    std::size_t w = firstMoved, skip[kParticleKinds] = {dropOf[0], dropOf[1], dropOf[2], dropOf[3]};
    for (std::size_t i = w; i < n0; ++i) {
      if (fate(i) != Keep)
        continue;
      std::size_t &skipKind = skip[int(kind(i))];
      if (skipKind > 0) {
        --skipKind;
        continue;
      }
      if (w != i)
        moveParticle(w, i);
      ++w;
    }
    kept = w;
  }

  // 2. Seeding at the back (no reallocation: n ≤ capacity, reserved up front), of the new
  // particles this piece owns.
  const std::size_t mOwned = ownedCount(step * layout.all, layout, coreSteps, partition_.piece,
                                        partition_.pieces);
  const std::size_t n = kept + mOwned;
  // A piece whose particles outgrow its share (partitioned runs, uneven losses): half as much
  // again, up to the cap (n never exceeds it), and the whole device copy pushed again.
  const bool grown = n > reserved_;
  if (grown)
    reserveStorage(std::min(capacity_, std::max(n, reserved_ + reserved_ / 2)));
  resizeState(kept, n);
  seed(flow, step, ground, kept, coreSteps, dt / double(coreSteps), layout.seeded);
  stats_.seeded = mOwned;

  // 3. Advection of all, then ageing.
  device_.push(grown ? 0 : std::min(firstMoved, kept), n); // what compaction moved, the new ones
  if (terrain_) {
    x0_.assign(x_.begin(), x_.end()); // within the reserved cap: no allocation
    y0_.assign(y_.begin(), y_.end());
    z0_.assign(z_.begin(), z_.end());
  }
  {
    // The core's motion since the hints were recorded (every step, so that it is always
    // measured from the last step's core), and the hints' local bound it gives.
    const double motion = hinted ? motion_.update(flow) : -1.0;
    FlowField bounded = flow;
    bounded.hintBounds = hinted ? motion_.segmentBounds() : nullptr;
    // A step of several core steps takes its midpoint from the particle's span where the
    // span walk's radius allows (theory.md §4.4): a function of this snapshot alone.
    bounded.spanWalkRadius = hinted && substepped && coreSteps > 1 ? coreSpanWalkRadius(flow) : 0.0;
    const DeviceFlowField field(bounded, execution_.executor);
    lastSubsteps_ = 0;
    if (substepped && kernels_.advectSubstepped) {
      lastSubsteps_ = kernels_.advectSubstepped(
          field.device(), dt, settings_.maxTurn, settings_.fixedSubsteps, x_.data(), y_.data(),
          z_.data(), hinted ? hints_.data() : nullptr, motion, n, execution_, coreCarry,
          coreSteps > 1); // swirl-following substeps over several core steps (theory.md §4.4)
    } else if (hinted && kernels_.advectHinted)
      kernels_.advectHinted(field.device(), dt, x_.data(), y_.data(), z_.data(), hints_.data(),
                            motion, n, execution_);
    else
      kernels_.advect(field.device(), dt, x_.data(), y_.data(), z_.data(), n, execution_);
  }
  device_.pull(0, n);
  if (fire_ && rise(dt, n, threads))
    device_.push(0, n); // the host moved them: the device copy again
  if (terrain_)
    collideAndCompact(threads);
  if (sea_) {
    // The spray and everything else under the water at the step's end: back onto it.
    // (Their hints' certificates lowered by the lift: they bound the distance from where the
    // particles are.)
    const std::size_t lifted =
        liftOntoSea(*sea_, seaTime_ + dt, x_.data(), y_.data(), z_.data(), count(), threads,
                    keptHints());
    stats_.slid = lifted;
    if (lifted > 0)
      device_.push(0, count());
  }
  double *age = age_.data();
  const std::int64_t total = std::int64_t(count());

#pragma omp parallel for simd schedule(static) num_threads(threads) if (total > 4096)
  for (std::int64_t i = 0; i < total; ++i)
    age[i] += dt;
}

void ParticleSystem::setTerrain(const TerrainMeshView *terrain, TerrainCollision mode,
                                bool moving) {
  if (terrain && fire_)
    throw Error("\"particles.flame_per_step\" = " + std::to_string(settings_.flamePerStep) +
                    ", \"particles.smoke_per_step\" = " +
                    std::to_string(settings_.smokePerStep) +
                    ": a fire does not combine with a heightfield terrain (its scalars and the "
                    "terrain's positions would pass the 64 bytes a particle, theory.md §8.1); "
                    "allowed with a heightfield: 0",
                "particles.flame_per_step", std::to_string(settings_.flamePerStep));
  terrain_ = terrain;
  collision_ = mode;
  terrainMoves_ = moving;
  for (std::vector<double> *v : {&x0_, &y0_, &z0_}) {
    v->clear();
    if (terrain)
      v->reserve(reserved_);
    else
      v->shrink_to_fit();
  }
  // The persistent hints give way to the terrain's 24 bytes (64 bytes a particle in all):
  // without them the search starts cold, with the same results.
  const bool wasHinted = hints_.capacity() > 0;
  motion_.reset();
  if (terrain) {
    hints_.clear();
    hints_.shrink_to_fit();
  } else if (!wasHinted) {
    hints_.reserve(reserved_);
    hints_.assign(count(), ParticleHint());
  }
  if (wasHinted != (hints_.capacity() > 0) && device_.resident()) {
    device_.attach(x_.data(), y_.data(), z_.data(), reserved_, execution_.executor,
                   hints_.capacity() > 0 ? hints_.data() : nullptr);
    device_.push(0, count());
  }
}

void ParticleSystem::moveParticle(std::size_t to, std::size_t from) {
  x_[to] = x_[from];
  y_[to] = y_[from];
  z_[to] = z_[from];
  age_[to] = age_[from];
  id_[to] = id_[from];
  if (fire_) {
    theta0_[to] = theta0_[from];
    flame0_[to] = flame0_[from];
  }
  if (!terrain_)
    hints_[to] = hints_[from];
}

void ParticleSystem::resizeState(std::size_t kept, std::size_t n) {
  for (std::vector<double> *v : {&x_, &y_, &z_, &age_}) {
    v->resize(kept);
    v->resize(n);
  }
  id_.resize(kept);
  id_.resize(n);
  if (fire_) {
    for (std::vector<float> *v : {&theta0_, &flame0_}) {
      v->resize(kept);
      v->resize(n);
    }
  }
  if (!terrain_) { // the new particles have no hint yet
    hints_.resize(kept);
    hints_.resize(n);
  }
}

void ParticleSystem::collideAndCompact(int threads) {
  const std::size_t n = count();
  const TerrainCollisionCounts c = collideWithTerrain(
      *terrain_, collision_, terrainMoves_, x0_.data(), y0_.data(), z0_.data(), x_.data(), y_.data(),
      z_.data(), n, threads);
  stats_.hitTerrain = c.removed;
  stats_.slid = c.slid;
  if (c.removed == 0 && c.slid == 0)
    return;
  // Stable compaction of the removed ones (flagged x0 = NaN), then the device copy.
  std::size_t w = 0, first = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(x0_[i])) {
      first = std::min(first, i);
      continue;
    }
    if (w != i)
      moveParticle(w, i);
    ++w;
  }
  resizeState(w, w);
  device_.push(c.slid > 0 ? 0 : std::min(first, w), w);
}

void ParticleSystem::seed(const FlowField &flow, std::int64_t step, const GroundPlane &ground,
                          std::size_t begin, int coreSteps, double coreDt,
                          const std::size_t seeded[kParticleKinds]) {
  SeedLayout layout(settings_, coreSteps, kindCap_);
  for (int k = 0; k < kParticleKinds; ++k)
    layout.seeded[k] = seeded[k];
  const std::uint64_t seed = settings_.seed;
  const std::uint64_t key = std::uint64_t(step);
  const std::int64_t firstId = step * layout.all;
  // The global indices i of this step's seeds that this piece owns, i0, i0 + P, ... (all of
  // them, in order, for one piece); w is where particle i goes.
  const std::size_t i0 = firstOwnedOffset(firstId, partition_.piece, partition_.pieces);
  const std::size_t stride = std::size_t(partition_.pieces);
  const std::size_t end = layout.end(coreSteps);
  const bool all = layout.total() == end;
  // "base": the disk on the ground around the core's ground point.
  const Vec3 g0 = groundPointOfCore(flow, ground);
  Vec3 g1, g2;
  orthonormalBasis(ground.normal, g1, g2);
  const double baseRadius = layout.total() > 0
                                ? settings_.emitRadiusFactor * profileRadiusAt(flow, 0.0)
                                : 0.0;
  // "core": a random arc length, then the disk perpendicular to the core there.
  const int nv = flow.nVertices;
  const double *arc = flow.arcLength;
  const double length = arc[nv - 1];
  auto inTube = [&](std::size_t i, double k) {
    double u01[2], u23[2]; // u₀, u₁ (stream 0) and u₂ (stream 1)
    counterUniform2(seed, key, std::uint32_t(i), 0, u01);
    counterUniform2(seed, key, std::uint32_t(i), 1, u23);
    const double s = length * u01[0];
    // Segment j with arc[j] <= s < arc[j+1] (the last segment for s = L).
    const int j = std::clamp(int(std::upper_bound(arc, arc + nv, s) - arc) - 1, 0, nv - 2);
    // The point and tangent of the core's smooth curve there (CoreCurve.h), at the span
    // parameter whose arc length coreClosestPoint reports as s: z = arc[j] + u ℓ_j.
    const double span = arc[j + 1] - arc[j];
    const double u = span > 0.0 ? std::clamp((s - arc[j]) / span, 0.0, 1.0) : 0.0;
    double c[3], d1[3];
    coreSpanEval(flow, j, u, c, d1);
    Vec3 tangent(d1[0], d1[1], d1[2]);
    if (!(glm::length(tangent) > 0.0)) // a degenerate span: the chord, then +z
      tangent = vertex(flow.core, j + 1) - vertex(flow.core, j);
    const double tl = glm::length(tangent);
    tangent = tl > 0.0 ? tangent / tl : Vec3(0.0, 0.0, 1.0);
    Vec3 e1, e2;
    orthonormalBasis(tangent, e1, e2);
    const double rho = k * profileRadiusAt(flow, s) * std::sqrt(u01[1]);
    const double theta = 2.0 * kPi * u23[0];
    return Vec3(c[0], c[1], c[2]) + (rho * std::cos(theta)) * e1 + (rho * std::sin(theta)) * e2;
  };
  auto onGround = [&](std::size_t i) {
    double u[2];
    counterUniform2(seed, key, std::uint32_t(i), 0, u);
    const double rho = baseRadius * std::sqrt(u[0]);
    const double theta = 2.0 * kPi * u[1];
    Vec3 p = g0 + (rho * std::cos(theta)) * g1 + (rho * std::sin(theta)) * g2;
    double zs = 0.0, ns[3];
    if (terrain_ && terrainHeightAt(*terrain_, p.x, p.y, zs, ns))
      p.z = zs; // on the terrain's surface (a seed off the TIN is removed by pass 4)
    else if (sea_) { // the spray: on the water surface at the step's start
      double hx = 0.0, hy = 0.0;
      p.z = seaHeight(*sea_, p.x, p.y, seaTime_, hx, hy);
    }
    return p;
  };
  // Flame and smoke (theory.md §4.7): the burning disk of radius fire_radius around the core's
  // ground point; the noise of the fire's scalars at the seed point and time t_s = m dt_core,
  // m = ⌊id / P⌋ the core step of the particle's id.
  const ParticleSettings &st = settings_;
  auto inFire = [&](std::size_t i, std::uint32_t stream) {
    double u[2];
    counterUniform2(seed, key, std::uint32_t(i), stream, u);
    const double rho = st.fireRadius * std::sqrt(u[0]);
    const double theta = 2.0 * kPi * u[1];
    return g0 + (rho * std::cos(theta)) * g1 + (rho * std::sin(theta)) * g2;
  };
  // Smoke: of four candidates of the disk, the one where the flame noise is largest.
  auto whereItBurns = [&](std::size_t i, double seedTime) {
    Vec3 best = inFire(i, 0);
    double most = fireNoise(seed, kFireChannelFlame, best.x, best.y, best.z, seedTime,
                            st.fireNoiseScale, st.fireNoiseTime);
    for (std::uint32_t c = 1; c < 4; ++c) {
      const Vec3 p = inFire(i, c);
      const double n = fireNoise(seed, kFireChannelFlame, p.x, p.y, p.z, seedTime,
                                 st.fireNoiseScale, st.fireNoiseTime);
      if (n > most) {
        most = n;
        best = p;
      }
    }
    return best;
  };
  std::size_t w = begin;
  for (std::size_t i = i0; i < end; i += stride) {
    if (!all && !layout.seeds(i))
      continue;
    const ParticleKind kind = layout.kindOf(i);
    const double seedTime = double(step + std::int64_t(i) / layout.all) * coreDt;
    Vec3 p;
    if (kind == ParticleKind::Condensation)
      p = inTube(i, 1.0); // the visible funnel: inside r < f(s) (theory.md §4.5)
    else if (kind == ParticleKind::Flame)
      p = inFire(i, 0);
    else if (kind == ParticleKind::Smoke)
      p = whereItBurns(i, seedTime);
    else if (settings_.emit == EmitMode::Base)
      p = onGround(i);
    else
      p = inTube(i, settings_.emitRadiusFactor);
    x_[w] = p.x;
    y_[w] = p.y;
    z_[w] = p.z;
    age_[w] = 0.0;
    id_[w] = firstId + std::int64_t(i);
    if (fire_) {
      const bool hot = kind == ParticleKind::Flame || kind == ParticleKind::Smoke;
      theta0_[w] = hot ? float(fireInitialExcess(seed, p.x, p.y, p.z, seedTime, st.fireNoiseScale,
                                                 st.fireNoiseTime, st.fireTemperature))
                       : 0.0f;
      flame0_[w] = kind == ParticleKind::Flame
                       ? float(fireInitialFlame(seed, p.x, p.y, p.z, seedTime, st.fireNoiseScale,
                                                st.fireNoiseTime))
                       : 0.0f;
    }
    ++w;
  }
}

bool ParticleSystem::rise(double dt, std::size_t n, int threads) {
  const double b = settings_.buoyancy, tau = settings_.coolingTime;
  const float *theta0 = theta0_.data();
  const double *age = age_.data();
  double *z = z_.data();
  // The persistent hints' certificates lowered by the rise: they bound the distance from where
  // the particles are (lowerParticleHint).
  ParticleHint *hints = keptHints(); // (n = count())
  const std::int64_t count = std::int64_t(n);
  if (!(b > 0.0) || count == 0)
    return false;
  // Vertical (+z, against gravity): each particle's own exact integral (ParticleFire.h), so the
  // result is the same for any thread count.
#pragma omp parallel for schedule(static) num_threads(threads) if (count > 4096)
  for (std::int64_t i = 0; i < count; ++i)
    if (theta0[i] > 0.0f) {
      const double dz = fireBuoyantRise(double(theta0[i]), age[i], dt, b, tau);
      z[i] += dz;
      if (hints)
        lowerParticleHint(hints[i], std::abs(dz));
    }
  return true;
}

void ParticleSystem::output(const FlowField &flow, const ParticleOutput &out) const {
  const std::size_t n = count();
  if (out.points)
    for (std::size_t i = 0; i < n; ++i) {
      out.points[3 * i] = x_[i];
      out.points[3 * i + 1] = y_[i];
      out.points[3 * i + 2] = z_[i];
    }
  if (out.id)
    std::copy(id_.begin(), id_.end(), out.id);
  if (out.age)
    std::copy(age_.begin(), age_.end(), out.age);
  if (out.kind)
    for (std::size_t i = 0; i < n; ++i)
      out.kind[i] = std::uint8_t(kind(i));
  // The fire's scalars (theory.md §4.7): closed forms of θ₀, F₀ and the age; without a fire
  // every particle is at the ambient temperature with no flame.
  const double ambient = settings_.ambientTemperature;
  if (out.temperature)
    for (std::size_t i = 0; i < n; ++i)
      out.temperature[i] =
          fire_ ? ambient + double(theta0_[i]) * std::exp(-age_[i] / settings_.coolingTime)
                : ambient;
  if (out.flame)
    for (std::size_t i = 0; i < n; ++i)
      out.flame[i] = fire_ ? double(flame0_[i]) * std::exp(-age_[i] / settings_.flameTime) : 0.0;
  ParticleFlowOutput fo;
  fo.velocity = out.velocity;
  fo.speed = out.speed;
  fo.streamFunction = out.streamFunction;
  fo.r = out.r;
  fo.z = out.z;
  if (n == 0 || !(fo.velocity || fo.speed || fo.streamFunction || fo.r || fo.z))
    return;
  // The searches start from the persistent hints, as the next step's first stage would (its
  // snapshot is normally this one): their certificates lowered by the core's motion since the
  // last step recorded them, without remembering this snapshot (the next step measures its
  // own motion from the last step's core). The same bits as a cold search.
  const ParticleHint *hints = this->hints(); // none with a terrain
  std::vector<double> bounds, moved; // a few kB a frame (64 segments: 1 kB)
  const double motion = hints ? motion_.peek(flow, bounds, moved) : -1.0;
  FlowField bounded = flow;
  bounded.hintBounds = hints && !bounds.empty() ? bounds.data() : nullptr;
  const DeviceFlowField field(bounded, execution_.executor);
  kernels_.evaluate(field.device(), x_.data(), y_.data(), z_.data(), n, fo, execution_, hints,
                    motion);
}

} // namespace tf
