// TwisterForge engine: the funnel profile r = f(z) of one keyframe (theory.md §3.1).
//
// A profile is a list of control points (z_m, r_m), z strictly increasing, r > 0, interpolated
// by a natural C² cubic spline r = f(z) (f'' = 0 at both ends). Two points give a straight line.
// Outside [zMin, zMax] the profile is continued C¹ (theory.md §3.1): with the end value f_e, the
// end slope f'_e and a fading length h,
//     f(z) = f_e + f'_e h (1 − e^{−(z − z_e)/h}),   f'(z) = f'_e e^{−(z − z_e)/h}   above the top,
//     f(z) = f_e − f'_e h (1 − e^{−(z_e − z)/h}),   f'(z) = f'_e e^{−(z_e − z)/h}   below the base,
// h the length of the end span, shortened where the profile narrows outward (f'_e < 0 above the
// top, f'_e > 0 below the base) to f_e / (2 |f'_e|), so that f stays above f_e / 2 > 0. f and f'
// are continuous at the end knots and f' is the exact derivative of f (the velocity uses f': a
// kink in f would be a jump in the flow); f'' jumps there (the natural spline's 0 to −f'_e / h).
//
// The spline is built once (a tridiagonal solve, O(n)). Evaluation is a binary search for the
// interval (O(log n)) and a cubic, with no allocation, so radius()/slope() can be called from
// the particle hot loop.
//
// radius() returns what the spline gives: for wild control points a cubic piece can overshoot
// and dip below zero between two points even though every r_m > 0. The spline does not clamp
// (theory.md §7.1: nothing is silently clamped); callers check with minRadius().
#pragma once

#include "Vec.h"

#include <cstddef>
#include <string>
#include <vector>

namespace tf {

class ProfileSpline {
public:
  /// Builds the spline through zr[m] = (z_m, r_m). Throws tf::Error when there are fewer than
  /// 2 points, a value is not finite, some r_m <= 0 or z is not strictly increasing. The message
  /// starts with `name` (e.g. "profile" or "keyframes[2].profile") and names the point (0-based).
  explicit ProfileSpline(const std::vector<Vec2> &zr, const std::string &name = "profile");

  /// Same as the constructor; reads better at call sites.
  static ProfileSpline fromPoints(const std::vector<Vec2> &zr, const std::string &name = "profile");

  /// f(z); the C¹ extension (top of this file) outside [zMin, zMax].
  double radius(double z) const;
  /// f'(z), analytic, the derivative of radius() everywhere (at z = zMin or zMax the spline's).
  double slope(double z) const;
  /// f''(z), analytic; 0 at both end knots (natural spline), the extension's outside.
  double curvature2(double z) const;

  /// The fading length h of the extension above the top (top = true) or below the base.
  double extensionLength(bool top) const { return top ? hTop_ : hBottom_; }
  /// The end slopes f'(zMax) and f'(zMin) of the spline.
  double endSlope(bool top) const { return top ? slopeTop_ : slopeBottom_; }

  double zMin() const { return points_.front().x; }
  double zMax() const { return points_.back().x; }
  /// The control points (z, r) the spline was built from.
  const std::vector<Vec2> &points() const { return points_; }
  /// Second derivatives f''(z_m) at the knots (the unknowns of the tridiagonal solve).
  const std::vector<double> &knotCurvatures() const { return m_; }

  /// Smallest radius() over every knot and `samples` evenly spaced z in [zMin, zMax]
  /// (samples >= 2), so callers can reject a profile whose spline dips to r <= 0.
  double minRadius(int samples) const;

private:
  /// The cubic piece containing z (clamped to the first/last piece) in the symmetric form of
  /// The natural spline of theory.md §3.1: A = (z_{i+1} - z)/h, B = (z - z_i)/h, h = z_{i+1} - z_i.
  struct Piece {
    std::size_t i;
    double h, A, B;
  };
  Piece locate(double z) const;
  /// f' on piece p (the spline's analytic slope).
  double pieceSlope(const Piece &p) const;
  /// The natural spline's knot curvatures M (n >= 3 points).
  void solveCurvatures();

  std::vector<Vec2> points_;  ///< (z_m, r_m)
  std::vector<double> m_;     ///< M_m = f''(z_m), M_0 = M_{n-1} = 0
  double slopeTop_ = 0.0, slopeBottom_ = 0.0; ///< f'(zMax), f'(zMin)
  double hTop_ = 1.0, hBottom_ = 1.0;         ///< fading lengths of the extension
};

} // namespace tf
