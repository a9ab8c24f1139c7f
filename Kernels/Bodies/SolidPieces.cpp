#include "Bodies/SolidPieces.h"

#include "Error.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <string>

namespace tf {

std::vector<SolidPiece> splitSolidPieces(const std::vector<Vec3> &points,
                                         const std::vector<std::array<std::int64_t, 3>> &triangles,
                                         const std::vector<std::int64_t> *pieceIds) {
  if (triangles.empty())
    throw Error("solids: the input has no polygons (pieces must be closed triangle surfaces)");
  if (pieceIds && pieceIds->size() != triangles.size())
    throw Error("solids: " + std::to_string(pieceIds->size()) + " piece ids for " +
                std::to_string(triangles.size()) + " triangles; give one id per triangle");
  // Weld coincident points (exact coordinates), so that a surface written with split
  // vertices is still closed.
  std::map<std::array<double, 3>, std::int64_t> merged;
  std::vector<std::int64_t> pointOf(points.size());
  std::vector<Vec3> coords;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 &x = points[i];
    const auto key = std::array<double, 3>{x.x, x.y, x.z};
    const auto it = merged.emplace(key, std::int64_t(coords.size()));
    if (it.second)
      coords.push_back(x);
    pointOf[i] = it.first->second;
  }
  std::vector<std::array<std::int64_t, 3>> tris(triangles.size());
  std::vector<std::int64_t> triPiece(triangles.size(), -1);
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const std::int64_t p = triangles[i][std::size_t(k)];
      if (p < 0 || std::uint64_t(p) >= points.size())
        throw Error("solids: triangle " + std::to_string(i) + " refers to point " +
                    std::to_string(p) + " of " + std::to_string(points.size()));
      tris[i][std::size_t(k)] = pointOf[std::size_t(p)];
    }
    if (pieceIds) {
      const std::int64_t id = (*pieceIds)[i];
      if (id < 0)
        throw Error("solids: piece ids must be non-negative integers, got " +
                    std::to_string(id) + " at triangle " + std::to_string(i));
      triPiece[i] = id;
    }
  }
  if (!pieceIds) {
    // Connected components over shared points (union-find); a component is named by its
    // smallest welded point.
    std::vector<std::int64_t> parent(coords.size());
    std::iota(parent.begin(), parent.end(), std::int64_t(0));
    auto find = [&parent](std::int64_t i) {
      while (parent[std::size_t(i)] != i)
        i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
      return i;
    };
    for (const auto &t : tris)
      for (int k = 1; k < 3; ++k) {
        const std::int64_t a = find(t[0]), b = find(t[std::size_t(k)]);
        if (a != b)
          parent[std::size_t(std::max(a, b))] = std::min(a, b);
      }
    for (std::size_t i = 0; i < tris.size(); ++i)
      triPiece[i] = find(tris[i][0]);
  }
  // Group, in order of first appearance, with each piece's own compact vertex list.
  std::vector<SolidPiece> pieces;
  std::map<std::int64_t, std::size_t> pieceOf;
  std::vector<std::map<std::int64_t, int>> local;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const auto it = pieceOf.emplace(triPiece[i], pieces.size());
    if (it.second) {
      pieces.emplace_back();
      local.emplace_back();
    }
    SolidPiece &piece = pieces[it.first->second];
    std::map<std::int64_t, int> &index = local[it.first->second];
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const std::int64_t p = tris[i][std::size_t(k)];
      const auto v = index.emplace(p, int(piece.vertices.size()));
      if (v.second)
        piece.vertices.push_back(coords[std::size_t(p)]);
      tri[std::size_t(k)] = v.first->second;
    }
    piece.triangles.push_back(tri);
  }
  return pieces;
}

} // namespace tf
