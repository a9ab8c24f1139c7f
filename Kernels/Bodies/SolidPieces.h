// TwisterForge engine: a triangle surface split into the rigid pieces of the solids
// (Solids.h; Documentation/theory.md, "Rigid solids").
//
// The input is what a mesh file holds: points, triangles into them and, optionally, a piece id
// per triangle. Coincident points (the same three coordinates, bit for bit) are welded first,
// so that a surface written with split vertices is still closed and still one piece. The
// triangles are then grouped:
//  * by their piece id when ids are given (one piece per distinct id);
//  * otherwise into connected components: two triangles are in one piece when a chain of
//    triangles sharing (welded) points joins them (union-find over the points).
// Pieces come in the order of their first triangle; each piece has its own compact vertex
// list, in the order its triangles first use the vertices, and its triangles in input order.
#pragma once

#include "Bodies/Solids.h"
#include "Vec.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tf {

/// The pieces of the triangle surface (points, triangles), grouped by `pieceIds` (one per
/// triangle) when it is not null and otherwise into connected components. Throws tf::Error
/// (naming "solids") when there are no triangles, a triangle refers to a point that does not
/// exist, `pieceIds` does not have one id per triangle or an id is negative.
std::vector<SolidPiece> splitSolidPieces(const std::vector<Vec3> &points,
                                         const std::vector<std::array<std::int64_t, 3>> &triangles,
                                         const std::vector<std::int64_t> *pieceIds = nullptr);

} // namespace tf
