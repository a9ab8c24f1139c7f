// TwisterForge engine: the funnel flow as a flat, device-copyable snapshot (theory.md §3).
//
// The particle kernels (host threads or OpenMP target offload) evaluate the velocity of the
// air around the core from this plain struct of numbers and raw arrays: no virtual calls, no
// STL, no allocation, so the same function compiles for the host and for a GPU. The host
// builds a snapshot once per particle step from the core, the funnel settings and the profile
// keyframes blended at that time (FunnelFlow.h: makeFlowField), keeping the arrays alive in a
// FlowFieldStorage while the snapshot is in use.
#pragma once

#include <cstdint>

namespace tf {

enum FlowSwirl : int { kSwirlBiotSavart = 0, kSwirlLocal = 1 };

/// The vortex-core law of the swirl (theory.md §3.3, "Core of maximum wind"; FunnelFlow.h).
enum FlowCoreModel : int {
  kCoreFilament = 0,    // Γ/(2π r̃), r̃ = √(r² + δ_f²): the paper's, unbounded core
  kCoreRankine = 1,     // solid body inside r_c, Γ/(2π r) outside
  kCoreBurgersRott = 2, // Γ/(2π r) (1 − exp(−r²/r₀²)), r₀ = r_c / 1.1209064
  kCoreVatistas = 3     // Γ r / (2π √(r_c⁴ + r⁴)) (Vatistas n = 2)
};

struct FlowField {
  // The core: nVertices points, xyz interleaved (3 × nVertices doubles), base first.
  int nVertices = 0;
  const double *core = nullptr;
  // Arc length from the base at each vertex (nVertices doubles).
  const double *arcLength = nullptr;
  // Unit tangent of the smooth (C¹) curve through the vertices, at each vertex (3 × n).
  const double *tangent = nullptr;

  double circulation = 0.0; // Γ (m²/s)
  double delta2 = 0.0;      // δ² of the core's Biot–Savart kernel
  double deltaF2 = 0.0;     // δ_f², regularization of the funnel's radius r̃ = √(r² + δ_f²)
  double alpha = 0.0;       // stream-function strength α (Ψ = α (r − f(z)))
  int swirl = kSwirlBiotSavart;
  // The core of maximum wind (theory.md §3.3): the swirl law, and r_c(z) = maxWindRadius · f(z),
  // the radius where a non-filament law peaks. The axial and radial flow share one regularized
  // radius r̃_f = √(r² + δ_f² + (updraftCoreFactor · r_c)²) (the r_c term only for a
  // non-filament law), so the stream surfaces r = f(z) + c stay exact. A snapshot made by hand
  // keeps the paper's filament law.
  int coreModel = kCoreFilament;
  double maxWindRadius = 1.0;     // κ
  double updraftCoreFactor = 1.0; // λ

  // Ground plane of the image filament (used by the biot_savart swirl).
  int hasGround = 0;
  double groundPoint[3] = {0.0, 0.0, 0.0};
  double groundNormal[3] = {0.0, 0.0, 1.0};

  // The profile f(z) at this time, tabulated on a uniform grid z_k = zMin + k·dz,
  // k = 0..nProfile−1, with f and f' at each node; evaluated by cubic Hermite interpolation
  // (so f' is the exact derivative of the interpolated f and r = f(z) + c stays a stream
  // surface). Beyond the table's ends f continues C¹ (theory.md §3.1): with u >= 0 the
  // distance past the end node, f = f_end ± Σ_k slope_k h_k (1 − e^{−u/h_k}) and
  // f' = Σ_k slope_k e^{−u/h_k} over the nTop (above zMax, +) or nBottom (below zMin, −) <= 4
  // terms of the blended keyframes' extensions (ProfileKeyframes::extension); 0 terms: constant.
  int nProfile = 0;
  double zMin = 0.0;
  double dz = 1.0;
  const double *profileRadius = nullptr;
  const double *profileSlope = nullptr;
  int nTop = 0, nBottom = 0;
  double topSlope[4] = {0.0, 0.0, 0.0, 0.0}, topLength[4] = {1.0, 1.0, 1.0, 1.0};
  double bottomSlope[4] = {0.0, 0.0, 0.0, 0.0}, bottomLength[4] = {1.0, 1.0, 1.0, 1.0};

  // The ambient wind at the snapshot's time (m/s, theory.md §3.3 "Ambient wind"): it carries
  // the whole tornado, so flowVelocity adds it to the funnel's velocity.
  double wind[3] = {0.0, 0.0, 0.0};

  // Divergence-free turbulence added to the velocity (theory.md §3.7; Turbulence.h): u_turb =
  // (A / kTurbulenceCurlRms) · L ∇×(ρ ψ), ψ the three channels of gradientNoise4 at
  // (x/L, y/L, z/L, turbulencePhase), ρ the ramp of the height above the ground plane (when
  // hasGround). turbulenceAmplitude A = 0 (the default): none, the velocity is the funnel's
  // bit for bit.
  double turbulenceAmplitude = 0.0; // A (m/s): the RMS of |u_turb| away from the ground
  double turbulenceLength = 1.0;    // L (m), > 0: the noise's lattice spacing, the eddies' size
  double turbulencePhase = 0.0;     // t / T, the noise's fourth coordinate at the snapshot's time
  std::uint64_t turbulenceSeed = 0; // the noise's seed (channels 0, 1, 2)
  // The suction vortices (theory.md §2.8): nSuction secondary filaments orbiting inside the
  // core of maximum wind, their vertices xyz interleaved one filament after the other (filament
  // k: vertices suctionStart[k] .. suctionStart[k + 1] − 1; nSuction + 1 offsets), each of
  // circulation suctionCirculation and Biot–Savart regularization suctionDelta2. Their velocity
  // and that of their images is added to the funnel velocity (exact sums, either swirl mode).
  // 0 (a snapshot made by hand, a scene without them): none.
  int nSuction = 0;
  const int *suctionStart = nullptr;
  const double *suctionVertices = nullptr;
  double suctionCirculation = 0.0;
  double suctionDelta2 = 0.0;

  // ---- Acceleration (theory.md §8.2). makeFlowField fills these from the core; a snapshot built
  // by hand may leave them null / 0, and the evaluation then uses the plain loops over all
  // segments (same results for the closest point, the same sum to round-off for the swirl).
  //
  // The power-basis coefficients c0, c1, c2, c3 (xyz each: 12 doubles per span, nVertices − 1
  // spans) of CoreCurve.h's Catmull–Rom spans, computed once per snapshot.
  const double *spanCoefficients = nullptr;
  // An upper bound on the distance between each curve span and its chord, over all spans:
  // max_j max_u |C_j(u) − q_j − u (q_{j+1} − q_j)| (CoreCurve.h: C_j − chord = u(u−1)(c2 + c3 +
  // c3 u), so 0.25 max(|c2 + c3|, |c2 + 2 c3|) per span). The closest point skips a
  // neighbouring span whose chord is farther than that from the nearest span's closest point
  // (CoreCurve.h coreSpanCannotWin: the same result). Negative: unknown, no span is skipped.
  double curveDeviation = -1.0;
  // The core's vertices as structure of arrays (all x, then all y, then all z: 3 × nVertices)
  // and the unit tangent of every polyline segment (SoA, 3 × (nVertices − 1); 0 for a
  // zero-length segment): the vectorized exact Biot–Savart loop of FunnelFlow.h.
  // The persistent hints' local bound (ParticleKernels.h CoreMotion::segmentBounds, theory.md
  // §8.2): 2 per polyline segment j, the largest displacement since the hints' step of the
  // segments kHintHalfWidth + 1 to kHintRing away from j, and the least distance from segment j
  // to the segments farther away (less a round-off margin); null: only the whole core's displacement.
  const double *hintBounds = nullptr;
  const double *coreSoA = nullptr;
  const double *segmentTangentSoA = nullptr;
  // The segment tree of the core (SegmentTree.h): treeLeaves = P (0: none), float records of
  // kNodeStride numbers for nodes 1 .. 2P − 1, relative to treeOrigin. Used for the nearest
  // polyline segment of the closest point (exact: the same segment as the linear scan) and,
  // when swirlTolerance > 0, for the Biot–Savart swirl (near segments exact, far chains by
  // their chords).
  int treeLeaves = 0;
  double treeOrigin[3] = {0.0, 0.0, 0.0};
  const float *treeNodes = nullptr;
  // The same core in float for the tree's exact sums over runs of segments: SoA vertices
  // relative to treeOrigin (3 × nVertices) and unit segment tangents (3 × (nVertices − 1)).
  const float *treeVertices = nullptr;
  const float *treeTangents = nullptr;
  // η of the "biot_savart" swirl: the tree's error on |v_BS + v_image| is at most
  // 2 η |Γ| / (2π ρ) (η for the core, η for the image; ρ the regularized distance r̃ to the
  // core, or beyond an end the distance to the end vertex). 0 (makeFlowField's default): the
  // exact sum over all segments. 5e-4 keeps v_θ within 1e-3 (TestAcceleration).
  double swirlTolerance = 0.0;
  // The radius of the particle steps' span walk (theory.md §4.4, "The midpoint from the
  // span"; ParticleKernels.h coreSpanWalkRadius): a particle step's midpoint closer than this
  // to its span's core point takes that point; 0 (the default): every midpoint searches.
  double spanWalkRadius = 0.0;
};

/// The batched samples' code for a step's midpoint from span j (FunnelFlowBatch.h
/// flowVelocityBatch's and ParticleKernels.h rk2SampleBatch's `span`: >= 0 a first sample's
/// span, −1 none, <= −2 a midpoint's span −2 − code; theory.md §4.4).
constexpr int midpointSpanCode(int j) { return -2 - j; }

/// A warm start for the closest point's nearest-segment search (CoreCurve.h,
/// coreNearestSegmentHinted; theory.md §8.2): at the point `point` the nearest polyline segment was
/// `segment`, and every segment k outside its window, |k − segment| > kHintHalfWidth, was at
/// least `far` metres away (a lower bound, less a round-off margin). segment < 0: no hint.
/// Plain numbers: device code passes it by pointer.
/// The window's half-width: 2, five segments. (One, three segments, was measured to leave
/// the certificates of about a third of the particles' first samples too weak to hold after a
/// 40 ms step at 30 to 100 m from the core, where the segments two away are only a metre or
/// two farther than the nearest: the search ran for them; performance.md.)
constexpr int kHintHalfWidth = 2;
struct CoreHint {
  int segment = -1;
  double far = 0.0;
  double point[3] = {0.0, 0.0, 0.0};
  /// Set by the caller on the hint to be filled: when the search runs, `far` is then the exact
  /// distance to the segments outside the window (CoreCurve.h coreTreeNearestSegment's
  /// exactFar, found in the same traversal, which then prunes less) instead of the search's own
  /// lower bound: worth it for a hint that persists
  /// over steps (ParticleHint), not for one used a few centimetres away (the RK2 midpoint).
  int exactFar = 0;
};

/// A particle's persistent hint (Particles.h, ParticleKernels.h rk2MidpointStep): the nearest
/// core segment of its last RK2 midpoint (−1: none) and `far`, a lower bound on the distance
/// from its position after that step to every segment k with |k − segment| > kHintHalfWidth of that step's
/// core (0: no certificate). The next step lowers `far` by how far the core's vertices moved
/// since (CoreMotion) and, when the certificate still holds, takes the nearest segment from
/// the window's 2 kHintHalfWidth + 1: the same segment as the search, found without it.
struct ParticleHint {
  std::int32_t segment = -1;
  float far = 0.0f;
};

/// A particle moved by `moved` (m, >= 0) after its hint was recorded (the fire's rise, the lift
/// onto the sea): its certificate lowered by as much (rounded down), so that it still bounds
/// the distance from where the particle is now.
inline void lowerParticleHint(ParticleHint &hint, double moved) {
  if (!(hint.far > 0.0f))
    return;
  const double far = double(hint.far) - moved;
  hint.far = far > 0.0 ? float(far * (1.0 - 1e-6)) : 0.0f; // NaN: 0
}

/// What flowVelocity() returns for a point x.
struct FlowSample {
  double velocity[3]; // m/s
  double psi;         // stream function Ψ = α (r − f(z))
  double r;           // distance to the core's local axis
  double z;           // arc length of the closest point (continued beyond the ends)
  // The swirl's frame (theory.md §4.4, the particles' swirl-following step): the unit tangent
  // of the closest point, x less the closest point, and the swirl's angular rate v_θ / r about
  // the tangent through the closest point (0 on the axis, or from a flow without a swirl).
  double tangent[3] = {0.0, 0.0, 0.0};
  double offset[3] = {0.0, 0.0, 0.0};
  double swirlRate = 0.0;
};

} // namespace tf
