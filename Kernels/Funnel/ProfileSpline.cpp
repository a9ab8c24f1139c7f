// TwisterForge engine: natural cubic spline profile r = f(z) (theory.md §3.1).
#include "Funnel/ProfileSpline.h"

#include "Error.h"
#include "Format.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tf {

namespace {

void validatePoints(const std::vector<Vec2> &zr, const std::string &name) {
  auto fail = [&name](const std::string &what) { throw Error(name + ": " + what); };
  if (zr.size() < 2) {
    std::ostringstream os;
    os << "needs at least 2 control points (z, r) (got " << zr.size() << ")";
    fail(os.str());
  }
  for (std::size_t m = 0; m < zr.size(); ++m) {
    const double z = zr[m].x, r = zr[m].y;
    std::ostringstream os;
    if (!std::isfinite(z) || !std::isfinite(r)) {
      os << "z and r must be finite (point " << m << ": z = " << formatNumber(z)
         << ", r = " << formatNumber(r) << ")";
      fail(os.str());
    }
    if (!(r > 0.0)) {
      os << "r must be > 0 (point " << m << ": r = " << formatNumber(r) << ")";
      fail(os.str());
    }
    if (m > 0 && !(z > zr[m - 1].x)) {
      os << "z must be strictly increasing (point " << m << ": z = " << formatNumber(z)
         << " <= previous " << formatNumber(zr[m - 1].x) << ")";
      fail(os.str());
    }
  }
}

} // namespace

ProfileSpline::ProfileSpline(const std::vector<Vec2> &zr, const std::string &name) {
  validatePoints(zr, name);
  points_ = zr;
  const std::size_t n = points_.size();
  m_.assign(n, 0.0);
  if (n >= 3)
    solveCurvatures();
  // The C¹ extension beyond the ends (top of ProfileSpline.h): the end slopes of the spline,
  // and h = the end span, shortened where f narrows outward so that f_e + (outward slope) h
  // stays >= f_e / 2.
  const auto piece = [this](std::size_t i, double z) {
    const double h = points_[i + 1].x - points_[i].x;
    return Piece{i, h, (points_[i + 1].x - z) / h, (z - points_[i].x) / h};
  };
  slopeBottom_ = pieceSlope(piece(0, zMin()));
  slopeTop_ = pieceSlope(piece(n - 2, zMax()));
  const auto fading = [](double span, double radius, double outwardSlope) {
    return outwardSlope < 0.0 ? std::min(span, radius / (2.0 * -outwardSlope)) : span;
  };
  hBottom_ = fading(points_[1].x - points_[0].x, points_.front().y, -slopeBottom_);
  hTop_ = fading(points_[n - 1].x - points_[n - 2].x, points_.back().y, slopeTop_);
}

void ProfileSpline::solveCurvatures() {
  const std::size_t n = points_.size();

  // Natural cubic spline (theory.md §3.1): with h_i = z_{i+1} - z_i and the chord slopes
  // s_i = (r_{i+1} - r_i) / h_i, continuity of f' at every interior knot gives, for i = 1..n-2,
  //     h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (s_i - s_{i-1}),
  // and the natural end conditions are M_0 = M_{n-1} = 0. The system is strictly diagonally
  // dominant, so the Thomas algorithm (no pivoting) is stable. O(n).
  auto h = [this](std::size_t i) { return points_[i + 1].x - points_[i].x; };
  auto s = [this, &h](std::size_t i) { return (points_[i + 1].y - points_[i].y) / h(i); };
  std::vector<double> cPrime(n, 0.0), dPrime(n, 0.0); // forward-swept super-diagonal, rhs
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double sub = (i > 1) ? h(i - 1) : 0.0; // M_0 = 0 drops the first sub-diagonal term
    const double diag = 2.0 * (h(i - 1) + h(i)) - sub * cPrime[i - 1];
    cPrime[i] = h(i) / diag;
    dPrime[i] = (6.0 * (s(i) - s(i - 1)) - sub * dPrime[i - 1]) / diag;
  }
  for (std::size_t i = n - 2; i >= 1; --i)
    m_[i] = dPrime[i] - cPrime[i] * m_[i + 1]; // m_[n-1] = 0 closes the back substitution
}

ProfileSpline ProfileSpline::fromPoints(const std::vector<Vec2> &zr, const std::string &name) {
  return ProfileSpline(zr, name);
}

ProfileSpline::Piece ProfileSpline::locate(double z) const {
  // Binary search for the last knot <= z, clamped to the pieces 0..n-2. No allocation.
  const auto above = std::upper_bound(points_.begin(), points_.end(), z,
                                      [](double v, const Vec2 &p) { return v < p.x; });
  const std::size_t last = points_.size() - 2;
  const std::size_t i =
      (above == points_.begin()) ? 0 : std::min(static_cast<std::size_t>(above - points_.begin()) - 1, last);
  const double h = points_[i + 1].x - points_[i].x;
  return {i, h, (points_[i + 1].x - z) / h, (z - points_[i].x) / h};
}

// On piece i, with A = (z_{i+1} - z)/h and B = (z - z_i)/h (theory.md §3.1, natural spline):
//   f   = A r_i + B r_{i+1} + [(A³ - A) M_i + (B³ - B) M_{i+1}] h² / 6
//   f'  = (r_{i+1} - r_i)/h - (3A² - 1) h M_i / 6 + (3B² - 1) h M_{i+1} / 6
//   f'' = A M_i + B M_{i+1}
double ProfileSpline::radius(double z) const {
  // The extension: f_e ± f'_e h (1 − e^{−u/h}), u >= 0 the distance beyond the end
  // (1 − e^{−x} as −expm1(−x): exact near the knot).
  if (z <= zMin())
    return points_.front().y + slopeBottom_ * hBottom_ * std::expm1(-(zMin() - z) / hBottom_);
  if (z >= zMax())
    return points_.back().y - slopeTop_ * hTop_ * std::expm1(-(z - zMax()) / hTop_);
  const Piece p = locate(z);
  const double A = p.A, B = p.B;
  return A * points_[p.i].y + B * points_[p.i + 1].y +
         ((A * A * A - A) * m_[p.i] + (B * B * B - B) * m_[p.i + 1]) * p.h * p.h / 6.0;
}

double ProfileSpline::slope(double z) const {
  if (z < zMin()) // the extension's f'_e e^{−u/h} (theory.md §3.1)
    return slopeBottom_ * std::exp(-(zMin() - z) / hBottom_);
  if (z > zMax())
    return slopeTop_ * std::exp(-(z - zMax()) / hTop_);
  return pieceSlope(locate(z));
}

double ProfileSpline::pieceSlope(const Piece &p) const {
  const double A = p.A, B = p.B;
  return (points_[p.i + 1].y - points_[p.i].y) / p.h -
         (3.0 * A * A - 1.0) * p.h * m_[p.i] / 6.0 + (3.0 * B * B - 1.0) * p.h * m_[p.i + 1] / 6.0;
}

double ProfileSpline::curvature2(double z) const {
  if (z < zMin())
    return slopeBottom_ / hBottom_ * std::exp(-(zMin() - z) / hBottom_);
  if (z > zMax())
    return -slopeTop_ / hTop_ * std::exp(-(z - zMax()) / hTop_);
  const Piece p = locate(z);
  return p.A * m_[p.i] + p.B * m_[p.i + 1];
}

double ProfileSpline::minRadius(int samples) const {
  if (samples < 2) {
    std::ostringstream os;
    os << "minRadius: samples must be >= 2 (got " << samples << ")";
    throw Error(os.str());
  }
  double best = points_.front().y;
  for (const Vec2 &p : points_)
    best = std::min(best, p.y);
  for (int k = 0; k < samples; ++k) {
    const double z = zMin() + (zMax() - zMin()) * k / (samples - 1);
    best = std::min(best, radius(z));
  }
  return best;
}

} // namespace tf
