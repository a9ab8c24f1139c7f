// TwisterForge engine: vector types. All engine geometry is double precision GLM.
#pragma once

#include <glm/glm.hpp>

namespace tf {

using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;

} // namespace tf
