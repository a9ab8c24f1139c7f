// TwisterForge engine: the air's velocity as the bodies see it (the debris and the solids,
// theory.md §9): the tornado's funnel flow, or a uniform wind for the closed-form tests.
#pragma once

#include "Funnel/FlowField.h"
#include "Vec.h"

namespace tf {

/// The air's velocity, as the debris and the solids see it. Implementations must be safe to
/// call from several threads at once (pure functions of the point).
class WindField {
public:
  virtual ~WindField() = default;
  virtual Vec3 velocity(const Vec3 &x) const = 0;
};

/// The tornado: the funnel flow of a snapshot (FunnelFlow.h: flowVelocity), the ambient wind
/// included (theory.md §3.3: the wind carries the debris and solids too).
class FlowFieldWind final : public WindField {
public:
  explicit FlowFieldWind(const FlowField &flow) : flow_(flow) {}
  Vec3 velocity(const Vec3 &x) const override;

private:
  const FlowField &flow_;
};

/// A uniform wind (still air for zero): the closed-form tests.
class UniformWind final : public WindField {
public:
  explicit UniformWind(const Vec3 &u = Vec3(0.0)) : u_(u) {}
  Vec3 velocity(const Vec3 &) const override { return u_; }

private:
  Vec3 u_;
};

} // namespace tf
