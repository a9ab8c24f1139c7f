// TwisterForge engine: from the user's control points to the core polyline (theory.md §2).
//
// The control points are interpolated either by a centripetal Catmull–Rom spline (C¹, passes
// through every point, no cusps or self-intersections within a span) or taken as a polyline,
// and the resulting curve is resampled by arc length into equal segments. End spans of an
// open spline use mirrored phantom points (P₋₁ = 2P₀ − P₁), so the end tangents follow the
// first and last chords.
#pragma once

#include "Core/CoreSettings.h"
#include "Vec.h"

#include <vector>

namespace tf {

/// A point of the centripetal Catmull–Rom span from p1 to p2 at u ∈ [0, 1].
Vec3 centripetalCatmullRom(const Vec3 &p0, const Vec3 &p1, const Vec3 &p2, const Vec3 &p3,
                           double u);

/// The curve through `controlPoints` resampled into `segments` equal arc-length segments:
/// segments + 1 points for an open curve (first and last control points kept exactly),
/// `segments` points for a closed one (the closing segment joins the last to the first).
/// A closed input whose last point repeats the first drops the repetition.
/// Throws tf::Error for fewer than 2 points (3 closed) or a curve of zero length.
std::vector<Vec3> resampleCurve(const std::vector<Vec3> &controlPoints,
                                CurveInterpolation interpolation, bool closed, int segments);

/// Length of the polyline pts (closing segment included when closed).
double polylineLength(const std::vector<Vec3> &pts, bool closed);

} // namespace tf
