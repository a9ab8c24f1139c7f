// TwisterForge engine: the parent vortex's flow that carries the suction vortices (theory.md
// §2.8, "Motion").
//
// The suction vortices orbit inside the core of maximum wind (R < r_c), where the thin core
// filament's Biot–Savart velocity Γ/(2πR) is not the wind of the parent vortex: the air there
// turns by the core law of theory.md §3.3 (Vatistas, Rankine, Burgers–Rott: nearly solid-body
// rotation inside r_c). So the core moves every vertex x of a suction vortex by
//
//   v_core(x) = v_θ(r, z) e_θ + U(z),
//
// v_θ the swirl the air has at x (FunnelFlow.h: the closest point q̂ on the smooth core curve, its
// arc length z and tangent t, r = |x − q̂|, e_θ = t × e_r, r_c = κ f_t(z), in the funnel's swirl
// mode: "local" Γ/(2π) r q(r), "biot_savart" |v_BS + v_image| (r² + δ²) q(r)), and U(z) the
// core's own velocity (its Biot–Savart, LIA and image, without the wind) at q̂, linear in the
// arc length between the vertices (the end vertex's beyond an end): the parent vortex moves
// as a whole and the air inside its core moves with it. The funnel's radial and axial flow
// (v_r, v_z of the stream function) are not part of it: they are the kinematic updraft of the
// funnel, not velocity induced by the core's vorticity.
//
// Host only (the filament stepping); prepare() reuses its storage, so a steady core allocates
// nothing per step. The profile table is rebuilt only when the time changes.
#pragma once

#include "Core/Filament.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/FunnelSettings.h"
#include "Funnel/ProfileKeyframes.h"

#include <vector>

namespace tf {

class ParentVortexFlow final : public CoupledCoreFlow {
public:
  /// The funnel (swirl mode, core law, κ) and the profile keyframes f_t(z) of the air's flow
  /// (both copied).
  ParentVortexFlow(const FunnelSettings &funnel, const ProfileKeyframes &profile);

  void prepare(const Filament &core, const std::vector<Vec3> &pts, const FilamentParams &params,
               const std::vector<Vec3> &own, double t) override;
  Vec3 velocityAt(const Vec3 &x) const override;

  /// The swirl part v_θ e_θ at x alone (the air's swirl at x without the wind).
  Vec3 swirlAt(const Vec3 &x) const;

private:
  FunnelSettings funnel_;
  ProfileKeyframes profile_;
  FlowFieldStorage storage_;
  FlowField ff_;
  Filament core_;           // the prepared points, with the core's topology
  std::vector<Vec3> own_;   // U at the vertices
  double tableTime_ = 0.0;
  bool hasTable_ = false;
};

} // namespace tf
