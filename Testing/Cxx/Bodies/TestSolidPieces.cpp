// A triangle surface split into rigid pieces (Kernels/Bodies/SolidPieces.h): welding of
// coincident points, connected components over shared points, grouping by given piece ids,
// the order of pieces and vertices, and bad input.
#include "Bodies/SolidPieces.h"
#include "Bodies/Solids.h"
#include "Error.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

using namespace tf;

namespace {

/// A triangle soup: what a mesh file holds.
struct Soup {
  std::vector<Vec3> points;
  std::vector<std::array<std::int64_t, 3>> triangles;
  std::vector<std::int64_t> ids;

  /// Appends `piece` with its own points (shared within the piece), every triangle with `id`.
  void add(const SolidPiece &piece, std::int64_t id = 0) {
    const std::int64_t base = std::int64_t(points.size());
    points.insert(points.end(), piece.vertices.begin(), piece.vertices.end());
    for (const auto &t : piece.triangles) {
      triangles.push_back({base + t[0], base + t[1], base + t[2]});
      ids.push_back(id);
    }
  }
  /// Appends `piece` with three points of its own per triangle (split vertices).
  void addSplit(const SolidPiece &piece, std::int64_t id = 0) {
    for (const auto &t : piece.triangles) {
      const std::int64_t base = std::int64_t(points.size());
      for (int k = 0; k < 3; ++k)
        points.push_back(piece.vertices[std::size_t(t[std::size_t(k)])]);
      triangles.push_back({base, base + 1, base + 2});
      ids.push_back(id);
    }
  }
};

/// The unit cube with its lower corner at `lo`.
SolidPiece cube(const Vec3 &lo) { return boxPiece(lo + Vec3(0.5), Vec3(0.5)); }

/// Every triangle of `piece`, as its three vertex positions, equals the same triangle of
/// `expected` (the same triangles in the same order, the same corner first).
void expectSameTriangles(const SolidPiece &piece, const SolidPiece &expected) {
  ASSERT_EQ(piece.triangles.size(), expected.triangles.size());
  for (std::size_t i = 0; i < piece.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = piece.vertices[std::size_t(piece.triangles[i][std::size_t(k)])];
      const Vec3 b = expected.vertices[std::size_t(expected.triangles[i][std::size_t(k)])];
      EXPECT_EQ(a, b) << "triangle " << i << " corner " << k;
    }
}

std::string errorOf(const Soup &s, bool ids) {
  try {
    splitSolidPieces(s.points, s.triangles, ids ? &s.ids : nullptr);
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(SolidPieces, SeparatedCubesAreTwoPieces) {
  Soup s;
  s.add(cube(Vec3(0.0)));
  s.add(cube(Vec3(2.0, 0.0, 0.0)));
  const std::vector<SolidPiece> pieces = splitSolidPieces(s.points, s.triangles);
  ASSERT_EQ(pieces.size(), 2u);
  for (std::size_t p = 0; p < 2; ++p) {
    EXPECT_EQ(pieces[p].vertices.size(), 8u);
    EXPECT_EQ(pieces[p].triangles.size(), 12u);
    EXPECT_DOUBLE_EQ(massProperties(pieces[p]).volume, 1.0);
  }
  // In the order of their first triangle: the cube at the origin first.
  expectSameTriangles(pieces[0], cube(Vec3(0.0)));
  expectSameTriangles(pieces[1], cube(Vec3(2.0, 0.0, 0.0)));
  EXPECT_DOUBLE_EQ(massProperties(pieces[1]).centroid.x, 2.5);
}

TEST(SolidPieces, CubesTouchingAtAVertexAreOnePiece) {
  // The second cube's lower corner is the first cube's upper corner, (1, 1, 1), written
  // twice in the input (once per cube): welded, it joins the two surfaces.
  Soup s;
  s.add(cube(Vec3(0.0)));
  s.add(cube(Vec3(1.0)));
  ASSERT_EQ(s.points.size(), 16u);
  const std::vector<SolidPiece> pieces = splitSolidPieces(s.points, s.triangles);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].vertices.size(), 15u); // 16 points, one shared
  EXPECT_EQ(pieces[0].triangles.size(), 24u);
  int shared = 0;
  for (const Vec3 &v : pieces[0].vertices)
    shared += v == Vec3(1.0);
  EXPECT_EQ(shared, 1);
}

TEST(SolidPieces, SplitVerticesAreWelded) {
  // A cube written with three points of its own per triangle (36 points): one closed piece
  // of 8 vertices, whose volume is the cube's.
  Soup s;
  s.addSplit(cube(Vec3(0.0)));
  ASSERT_EQ(s.points.size(), 36u);
  const std::vector<SolidPiece> pieces = splitSolidPieces(s.points, s.triangles);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].vertices.size(), 8u);
  expectSameTriangles(pieces[0], cube(Vec3(0.0)));
  EXPECT_DOUBLE_EQ(massProperties(pieces[0]).volume, 1.0);
  // The vertices in the order the triangles first use them.
  const SolidPiece c = cube(Vec3(0.0));
  const int order[8] = {0, 2, 3, 1, 4, 5, 7, 6}; // triangles {0,2,3}, {0,3,1}, {4,5,7}, {4,7,6}
  for (int k = 0; k < 8; ++k)
    EXPECT_EQ(pieces[0].vertices[std::size_t(k)], c.vertices[std::size_t(order[k])]) << k;
  // Without welding the split cube would fall apart into 12 single triangles; a point that
  // differs in the last bit is not welded.
  Soup t = s;
  t.points[0].x = std::nextafter(t.points[0].x, 1.0);
  const std::vector<SolidPiece> apart = splitSolidPieces(t.points, t.triangles);
  ASSERT_EQ(apart.size(), 1u); // still connected through its other two corners
  EXPECT_EQ(apart[0].vertices.size(), 9u);
}

TEST(SolidPieces, PieceIdsOverrideConnectedComponents) {
  // Two cubes touching at a vertex: one piece by connected components, two by their ids.
  Soup s;
  s.add(cube(Vec3(0.0)), 7);
  s.add(cube(Vec3(1.0)), 3);
  std::vector<SolidPiece> pieces = splitSolidPieces(s.points, s.triangles, &s.ids);
  ASSERT_EQ(pieces.size(), 2u);
  // In the order of first appearance, not of the ids.
  expectSameTriangles(pieces[0], cube(Vec3(0.0)));
  expectSameTriangles(pieces[1], cube(Vec3(1.0)));
  EXPECT_EQ(pieces[0].vertices.size(), 8u);
  EXPECT_EQ(pieces[1].vertices.size(), 8u);
  EXPECT_EQ(splitSolidPieces(s.points, s.triangles).size(), 1u);

  // Two separated cubes with one id: one piece of both (16 vertices).
  Soup u;
  u.add(cube(Vec3(0.0)), 5);
  u.add(cube(Vec3(3.0)), 5);
  pieces = splitSolidPieces(u.points, u.triangles, &u.ids);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].vertices.size(), 16u);
  EXPECT_EQ(pieces[0].triangles.size(), 24u);
  EXPECT_DOUBLE_EQ(massProperties(pieces[0]).volume, 2.0);
  EXPECT_EQ(splitSolidPieces(u.points, u.triangles).size(), 2u);

  // Interleaved ids: the triangles of each id, in input order.
  Soup w;
  w.add(cube(Vec3(0.0)));
  for (std::size_t i = 0; i < w.ids.size(); ++i)
    w.ids[i] = std::int64_t(i % 2);
  pieces = splitSolidPieces(w.points, w.triangles, &w.ids);
  ASSERT_EQ(pieces.size(), 2u);
  const SolidPiece c = cube(Vec3(0.0));
  for (std::size_t p = 0; p < 2; ++p) {
    ASSERT_EQ(pieces[p].triangles.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(pieces[p].vertices[std::size_t(pieces[p].triangles[i][std::size_t(k)])],
                  c.vertices[std::size_t(c.triangles[2 * i + p][std::size_t(k)])]);
  }
}

TEST(SolidPieces, BadInputNamesSolids) {
  Soup none;
  EXPECT_NE(errorOf(none, false).find("solids: the input has no polygons"), std::string::npos);

  Soup s;
  s.add(cube(Vec3(0.0)), 1);
  s.ids[4] = -2;
  const std::string negative = errorOf(s, true);
  EXPECT_NE(negative.find("non-negative"), std::string::npos) << negative;
  EXPECT_NE(negative.find("-2"), std::string::npos) << negative;
  EXPECT_NE(negative.find("triangle 4"), std::string::npos) << negative;
  EXPECT_EQ(errorOf(s, false), ""); // ids not used: no error

  Soup fewer;
  fewer.add(cube(Vec3(0.0)));
  fewer.ids.pop_back();
  EXPECT_NE(errorOf(fewer, true).find("11 piece ids for 12 triangles"), std::string::npos);

  Soup outside;
  outside.add(cube(Vec3(0.0)));
  outside.triangles[3][1] = 8;
  const std::string range = errorOf(outside, false);
  EXPECT_NE(range.find("triangle 3 refers to point 8 of 8"), std::string::npos) << range;
  outside.triangles[3][1] = -1;
  EXPECT_NE(errorOf(outside, false).find("point -1"), std::string::npos);
}
