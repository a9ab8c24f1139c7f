// TwisterForge engine: the core's frames and per-vertex geometry (theory.md §3.4, §6).
//
// Bishop (parallel-transport) frames: segment j has the frame (T_j, N_j, B_j) with T_j its unit
// direction; N_{j+1} is N_j carried by the minimal rotation that takes T_j to T_{j+1}, so the
// frame never twists about the tangent. The first normal N_0 is the reference normal, carried in
// time (CoreFrameReference): at the start of a run the world axis least aligned with T_0, made
// perpendicular to it (x for a vertical core); after every step the previous N_0 carried by the
// minimal rotation that takes the previous T_0 to the new one (parallel transport in time), so
// the frames, the Normal/Binormal arrays and the funnel mesh turn with the core and never jump.
// Remeshing keeps the base vertex (an open core's), so the same rotation carries N_0 across a
// split of the first segment: the transport by arc length from the old first segment to the new.
// A ring whose vertex 0 is merged away starts one segment on: the minimal rotation between the
// adjacent segments is the Bishop transport along it, again the transport by arc length.
//
// A frame is also a rotation matrix R = [T N B] (columns; det R = +1 since B = T × N).
// theory.md §3.6:
//   * the frame of a vertex is the geodesic mean of its two segment frames,
//       R_i = R_a · exp(½ · log(R_aᵀ R_b))           (R_a, R_b the frames before / after q_i),
//     which for Bishop frames is exactly "R_a rotated half way, about T_a × T_b, towards R_b"
//     (R_b = Q R_a with Q the minimal rotation, so R_aᵀR_b = R_aᵀ Q R_a: half its log is half
//     the angle about the same axis); an open end takes its only segment's frame;
//   * inside segment j (vertex j to vertex j+1) the frame is interpolated in the log space of
//     rotations,  R(w) = R_j · exp(w · log(R_jᵀ R_{j+1})),  w ∈ [0, 1],
//     with R_j, R_{j+1} the VERTEX frames at the segment's ends (choice: the vertex
//     frames rather than the segment frames make the swept frame continuous across vertices).
// log is the principal logarithm (angle in [0, π]); exp is Rodrigues' formula. Both are
// written to stay accurate near angle 0 (series) and near π (axis from the symmetric part).
#pragma once

#include "Core/Filament.h"
#include "Vec.h"

#include <glm/mat3x3.hpp>

#include <cstddef>
#include <vector>

namespace tf {

/// A rotation / frame: columns (T, N, B). glm is column-major: R[0] is T.
using Mat3 = glm::dmat3;

struct FilamentGeometry {
  std::vector<Vec3> tangent, normal, binormal; ///< the vertex frames
  std::vector<double> curvature;               ///< |κb| of LocalInduction.h (0 at a free end)
  std::vector<double> arcLength;               ///< from the base along the polyline
  std::vector<Mat3> segmentFrame;              ///< Bishop frame [T N B] of each segment
};

/// v rotated about the unit axis k by angle theta (Rodrigues).
Vec3 rotateAbout(const Vec3 &v, const Vec3 &k, double theta);

/// The frame matrix with columns (t, n, b).
Mat3 frameMatrix(const Vec3 &t, const Vec3 &n, const Vec3 &b);

/// The rotation vector ω = θ k (unit axis k, angle θ ∈ [0, π]) of the rotation matrix R, i.e.
/// the principal log(R) written as a vector ([ω]× = log R). Accurate near θ = 0 (ω from the
/// antisymmetric part) and near θ = π (axis from the symmetric part, sign from the
/// antisymmetric part); at θ = π exactly either sign is a valid answer.
Vec3 rotationLog(const Mat3 &R);

/// exp([ω]×): the rotation by |ω| about ω/|ω| (Rodrigues, with a series for tiny |ω|).
Mat3 rotationExp(const Vec3 &omega);

/// The geodesic mean of two rotations: a · exp(½ log(aᵀ b)).
Mat3 geodesicMean(const Mat3 &a, const Mat3 &b);

/// Log-space interpolation a · exp(w · log(aᵀ b)): a at w = 0, b at w = 1 (for a relative
/// angle < π), the constant-speed geodesic between them.
Mat3 interpolateFrame(const Mat3 &a, const Mat3 &b, double w);

/// The vertex frame [T N B] of vertex i.
Mat3 vertexFrame(const FilamentGeometry &g, std::size_t i);

/// The frame inside segment j (vertex j to vertex j+1, or to vertex 0 for the closing segment
/// of a closed core) at w ∈ [0, 1]: R_j · exp(w · log(R_jᵀ R_{j+1})) of the vertex frames.
Mat3 interpolateFrame(const FilamentGeometry &g, std::size_t j, double w);

/// The unit tangent of f's first segment (+z for fewer than two vertices).
Vec3 firstSegmentTangent(const Filament &f);

/// The first segment's reference normal, carried in time with the core (see above): state of
/// a run, saved in its checkpoints.
struct CoreFrameReference {
  Vec3 tangent{0.0, 0.0, 1.0}; ///< the first segment's unit tangent when `normal` was set
  Vec3 normal{1.0, 0.0, 0.0};  ///< unit, perpendicular to `tangent`

  /// The start of a run: the world axis least aligned with f's first tangent, made
  /// perpendicular to it.
  static CoreFrameReference initial(const Filament &f);
  /// Carries the normal to f's current first tangent by the minimal rotation from the
  /// previous one (re-orthogonalized; unchanged for an antiparallel turn, which has no unique
  /// minimal rotation).
  void carry(const Filament &f);
};

/// The frames, curvature and arc length of f's vertices; `dynamics` supplies the end
/// neighbours (image vertices for anchored ends), so the curvature is the one LIA uses (a free
/// end's: of the circle through the last three vertices). `reference`: the first segment's
/// normal, carried in time (null: the world-axis choice of CoreFrameReference::initial).
FilamentGeometry filamentGeometry(const Filament &f, const FilamentDynamics &dynamics,
                                  const CoreFrameReference *reference = nullptr);

} // namespace tf
