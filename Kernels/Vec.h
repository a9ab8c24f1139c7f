// TwisterForge engine: vector types. All engine geometry is double precision GLM.
#pragma once

#include <glm/glm.hpp>

namespace tf {

using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;

/// π: the one definition for the engine, its filters and its tests (the double nearest to π;
/// a constexpr namespace constant, so the offloaded particle kernels can use it too).
inline constexpr double kPi = 3.14159265358979323846;

} // namespace tf
