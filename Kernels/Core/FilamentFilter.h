// TwisterForge engine: damping of grid-scale waves on the core (a choice; theory.md §2.6).
//
// The discrete filament (Biot–Savart without the incident segments, plus LIA) carries
// neutrally stable waves down to the segment length. Any local disturbance — the tethered top
// moving with the wind only while its neighbours move with the induced velocity, a remeshing
// split — excites the shortest of them, which never decay: the core keeps its shape to a few
// centimetres but its vertex velocities zig-zag by several m/s (the stripes of a core
// coloured by speed). A fourth-difference filter applied after every step,
//
//   q_i ← q_i − (ε/16) (q_{i−2} − 4 q_{i−1} + 6 q_i − 4 q_{i+1} + q_{i+2}),
//
// multiplies a wave of wavenumber k by 1 − ε sin⁴(kℓ/2): the zig-zag (kℓ = π) by 1 − ε, while
// a wave ten segments long loses ε·9e-3 and a 64-segment ring ε·6e-8 per step. It is applied
// to the vertices that have two neighbours on each side (all of a closed filament's).
#pragma once

#include "Core/Filament.h"

namespace tf {

/// One application of the filter with strength ε ∈ [0, 1] (0: nothing).
void dampGridScaleWaves(Filament &f, double epsilon, std::vector<Vec3> &scratch);

} // namespace tf
