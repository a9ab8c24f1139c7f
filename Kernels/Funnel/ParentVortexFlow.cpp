// TwisterForge engine: the parent vortex's flow carrying the suction vortices (theory.md §2.8);
// the equations are at the top of ParentVortexFlow.h.
#include "Funnel/ParentVortexFlow.h"

#include "Funnel/CoreCurve.h"

#include <cmath>

namespace tf {

ParentVortexFlow::ParentVortexFlow(const FunnelSettings &funnel, const ProfileKeyframes &profile)
    : funnel_(funnel), profile_(profile) {}

void ParentVortexFlow::prepare(const Filament &core, const std::vector<Vec3> &pts,
                               const FilamentParams &params, const std::vector<Vec3> &own,
                               double t) {
  core_.closed = core.closed;
  core_.baseAnchored = core.baseAnchored;
  core_.topAnchored = core.topAnchored;
  core_.points.assign(pts.begin(), pts.end());
  own_.assign(own.begin(), own.end());
  if (!hasTable_ || t != tableTime_) {
    // The air's snapshot at this time: the same Γ, δ², law, κ, swirl mode and profile table.
    ff_ = makeFlowField(storage_, core_, params, funnel_, profile_, t);
    tableTime_ = t;
    hasTable_ = true;
  } else {
    // The same time: the table stands; only the core (and the ground it is mirrored in) moved.
    storage_.curve.fill(core_);
    storage_.curve.attach(ff_);
    for (int k = 0; k < 3; ++k) {
      ff_.groundPoint[k] = params.ground.point[k];
      ff_.groundNormal[k] = params.ground.normal[k];
    }
  }
}

Vec3 ParentVortexFlow::swirlAt(const Vec3 &x) const {
  const CorePoint cp = coreClosestPoint(ff_, x.x, x.y, x.z);
  FlowTerms ft;
  flowRadialTerms(cp, x.x, x.y, x.z, ft);
  profileAt(ff_, cp.z, ft.f, ft.fp);
  flowLawTerms<false>(ff_, ft);
  if (!(ft.r > 0.0))
    return Vec3(0.0); // on the axis: no direction to turn in
  const double vt = ff_.swirl == kSwirlLocal ? flowLocalSwirl(ff_, ft)
                                             : flowBiotSavartSwirl(ff_, x.x, x.y, x.z, cp.z, ft);
  const Vec3 t(cp.tangent[0], cp.tangent[1], cp.tangent[2]);
  const Vec3 er = Vec3(ft.d[0], ft.d[1], ft.d[2]) / ft.r;
  return vt * glm::cross(t, er);
}

Vec3 ParentVortexFlow::velocityAt(const Vec3 &x) const {
  const CorePoint cp = coreClosestPoint(ff_, x.x, x.y, x.z);
  // U at the closest point: linear in the span's parameter (the arc length) between its
  // vertices, the end vertex's on the end lines beyond the base and the top.
  const int n = int(own_.size());
  Vec3 u(0.0);
  if (n > 0) {
    if (cp.span < 0)
      u = own_[0];
    else if (cp.span >= n - 1)
      u = own_[std::size_t(n - 1)];
    else
      u = (1.0 - cp.u) * own_[std::size_t(cp.span)] + cp.u * own_[std::size_t(cp.span + 1)];
  }
  return swirlAt(x) + u;
}

} // namespace tf
