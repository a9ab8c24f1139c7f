#include "FilamentFrames.h"

#include "LocalInduction.h"

#include <cmath>

namespace tf {

namespace {

// The axis and angle of the minimal rotation taking unit a to unit b.
bool minimalRotation(const Vec3 &a, const Vec3 &b, Vec3 &axis, double &angle) {
  const Vec3 c = glm::cross(a, b);
  const double s = glm::length(c);
  angle = std::atan2(s, glm::dot(a, b));
  if (s < 1e-14)
    return false; // parallel (or antiparallel: no unique minimal rotation, keep the frame)
  axis = c / s;
  return true;
}

Vec3 initialNormal(const Vec3 &t) {
  const Vec3 axes[3] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  Vec3 best = axes[0];
  double bestDot = std::abs(glm::dot(t, best));
  for (const Vec3 &a : axes) {
    if (std::abs(glm::dot(t, a)) < bestDot - 1e-12) {
      best = a;
      bestDot = std::abs(glm::dot(t, a));
    }
  }
  return glm::normalize(best - glm::dot(best, t) * t);
}

} // namespace

Vec3 rotateAbout(const Vec3 &v, const Vec3 &k, double theta) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return v * c + glm::cross(k, v) * s + k * (glm::dot(k, v) * (1.0 - c));
}

FilamentGeometry filamentGeometry(const Filament &f, const FilamentDynamics &dynamics) {
  FilamentGeometry g;
  const std::vector<Vec3> &q = f.points;
  const std::size_t n = q.size();
  g.tangent.assign(n, Vec3(0, 0, 1));
  g.normal.assign(n, Vec3(1, 0, 0));
  g.binormal.assign(n, Vec3(0, 1, 0));
  g.curvature.assign(n, 0.0);
  g.arcLength.assign(n, 0.0);
  if (n < 2)
    return g;

  for (std::size_t i = 1; i < n; ++i)
    g.arcLength[i] = g.arcLength[i - 1] + glm::length(q[i] - q[i - 1]);

  // Segment frames by parallel transport.
  const std::size_t segments = f.segmentCount();
  std::vector<Vec3> segT(segments), segN(segments);
  for (std::size_t j = 0; j < segments; ++j) {
    const Vec3 e = q[(j + 1) % n] - q[j];
    const double l = glm::length(e);
    segT[j] = l > 0.0 ? e / l : (j > 0 ? segT[j - 1] : Vec3(0, 0, 1));
  }
  segN[0] = initialNormal(segT[0]);
  for (std::size_t j = 1; j < segments; ++j) {
    Vec3 axis;
    double angle;
    Vec3 nrm = segN[j - 1];
    if (minimalRotation(segT[j - 1], segT[j], axis, angle))
      nrm = rotateAbout(nrm, axis, angle);
    // Re-orthogonalize against round-off drift.
    segN[j] = glm::normalize(nrm - glm::dot(nrm, segT[j]) * segT[j]);
  }

  // Vertex frames: the half-way rotation between the incident segments' frames.
  for (std::size_t i = 0; i < n; ++i) {
    const bool hasBefore = f.closed || i > 0;
    const bool hasAfter = f.closed || i < segments;
    const std::size_t jb = (i + segments - 1) % segments;
    const std::size_t ja = i % segments;
    Vec3 t, nrm;
    if (hasBefore && hasAfter) {
      t = segT[jb];
      nrm = segN[jb];
      Vec3 axis;
      double angle;
      if (minimalRotation(segT[jb], segT[ja], axis, angle)) {
        t = rotateAbout(t, axis, 0.5 * angle);
        nrm = rotateAbout(nrm, axis, 0.5 * angle);
      }
    } else if (hasAfter) {
      t = segT[ja];
      nrm = segN[ja];
    } else {
      t = segT[jb];
      nrm = segN[jb];
    }
    t = glm::normalize(t);
    nrm = glm::normalize(nrm - glm::dot(nrm, t) * t);
    g.tangent[i] = t;
    g.normal[i] = nrm;
    g.binormal[i] = glm::cross(t, nrm);

    Vec3 prev, next;
    if (dynamics.neighbours(f, q, i, prev, next))
      g.curvature[i] = glm::length(curvatureBinormal(prev, q[i], next));
  }
  return g;
}

} // namespace tf
