// The square patch of a plane terrain (Kernels/Terrain/PlanePatch.h): its corners lie on the
// plane, its normal is the plane's, it is centred at the foot of the given point and covers
// the stated extent, for flat, tilted and vertical planes.
#include "Terrain/PlanePatch.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace tf;

namespace {

void expectSquareOnPlane(const GroundPlane &g, const Vec3 &centre, double half) {
  const PlanePatch p = planePatch(g, centre, half);
  const double tol = 1e-12 * (1.0 + half + glm::length(centre));
  EXPECT_EQ(p.normal, g.normal);
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR(g.height(p.corners[std::size_t(k)]), 0.0, tol) << "corner " << k;
  // Centred at the foot of `centre`.
  const Vec3 foot = g.project(centre);
  const Vec3 mean = 0.25 * (p.corners[0] + p.corners[1] + p.corners[2] + p.corners[3]);
  EXPECT_NEAR(glm::length(mean - foot), 0.0, tol);
  // A square of side 2 half: four equal sides at right angles, diagonals 2√2 half.
  for (int k = 0; k < 4; ++k) {
    const Vec3 a = p.corners[std::size_t(k)], b = p.corners[std::size_t((k + 1) % 4)],
               c = p.corners[std::size_t((k + 2) % 4)];
    EXPECT_NEAR(glm::length(b - a), 2.0 * half, tol) << "side " << k;
    EXPECT_NEAR(glm::dot(b - a, c - b), 0.0, tol * half) << "corner angle " << k;
  }
  EXPECT_NEAR(glm::length(p.corners[2] - p.corners[0]), 2.0 * std::sqrt(2.0) * half, tol);
  // Each triangle faces the air along the plane's normal; together they cover (2 half)².
  double area = 0.0;
  for (const auto &t : p.triangles) {
    const Vec3 cr = glm::cross(p.corners[std::size_t(t[1])] - p.corners[std::size_t(t[0])],
                               p.corners[std::size_t(t[2])] - p.corners[std::size_t(t[0])]);
    area += 0.5 * glm::length(cr);
    EXPECT_NEAR(glm::length(glm::normalize(cr) - g.normal), 0.0, 1e-12);
  }
  EXPECT_NEAR(area, 4.0 * half * half, tol * half);
  // The extent: every point foot + u e1 + v e2, |u|, |v| <= half, lies in one of the two
  // triangles (xy-free test in the patch's own frame).
  const Vec3 e1 = 0.5 * (p.corners[1] - p.corners[0]) / half;
  const Vec3 e2 = 0.5 * (p.corners[3] - p.corners[0]) / half;
  for (double u : {-half, -0.3 * half, 0.0, 0.7 * half, half})
    for (double v : {-half, 0.2 * half, half}) {
      const Vec3 q = foot + u * e1 + v * e2;
      const double s = glm::dot(q - p.corners[0], e1) / (2.0 * half);
      const double t = glm::dot(q - p.corners[0], e2) / (2.0 * half);
      EXPECT_GE(s, -1e-12);
      EXPECT_LE(s, 1.0 + 1e-12);
      EXPECT_GE(t, -1e-12);
      EXPECT_LE(t, 1.0 + 1e-12);
    }
}

} // namespace

TEST(PlanePatch, FlatGroundIsTheSquareAroundTheFoot) {
  GroundPlane g; // z = 0, n = +z
  const PlanePatch p = planePatch(g, Vec3(3.0, 4.0, 100.0), 5.0);
  // e1 = −y, e2 = +x: the corners in this order, exactly.
  EXPECT_EQ(p.corners[0], Vec3(-2.0, 9.0, 0.0));
  EXPECT_EQ(p.corners[1], Vec3(-2.0, -1.0, 0.0));
  EXPECT_EQ(p.corners[2], Vec3(8.0, -1.0, 0.0));
  EXPECT_EQ(p.corners[3], Vec3(8.0, 9.0, 0.0));
  EXPECT_EQ(p.normal, Vec3(0.0, 0.0, 1.0));
  expectSquareOnPlane(g, Vec3(3.0, 4.0, 100.0), 5.0);
  GroundPlane raised;
  raised.point = Vec3(0.0, 0.0, 12.5);
  const PlanePatch q = planePatch(raised, Vec3(0.0), 1.0);
  for (const Vec3 &c : q.corners)
    EXPECT_EQ(c.z, 12.5);
}

TEST(PlanePatch, TiltedPlanes) {
  GroundPlane gentle; // |n_z| >= 0.9
  gentle.point = Vec3(10.0, -20.0, 3.0);
  gentle.normal = glm::normalize(Vec3(0.1, -0.2, 1.0));
  expectSquareOnPlane(gentle, Vec3(50.0, 60.0, 70.0), 2000.0);
  GroundPlane steep; // |n_z| < 0.9
  steep.point = Vec3(1.0, 1.0, 1.0);
  steep.normal = glm::normalize(Vec3(1.0, 2.0, 3.0));
  expectSquareOnPlane(steep, Vec3(-4.0, 0.5, 9.0), 0.75);
  GroundPlane wall; // a vertical plane: the other helper axis
  wall.normal = Vec3(1.0, 0.0, 0.0);
  expectSquareOnPlane(wall, Vec3(5.0, 2.0, -3.0), 10.0);
  const PlanePatch w = planePatch(wall, Vec3(5.0, 2.0, -3.0), 10.0);
  for (const Vec3 &c : w.corners)
    EXPECT_EQ(c.x, 0.0);
}
