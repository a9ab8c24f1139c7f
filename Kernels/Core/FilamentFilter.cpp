#include "Core/FilamentFilter.h"

namespace tf {

void dampGridScaleWaves(Filament &f, double epsilon, std::vector<Vec3> &scratch) {
  const std::size_t n = f.points.size();
  if (!(epsilon > 0.0) || n < 5)
    return;
  std::vector<Vec3> &q = f.points;
  scratch.assign(q.begin(), q.end());
  const double c = epsilon / 16.0;
  auto at = [&](long i) -> const Vec3 & { return scratch[std::size_t((i % long(n) + long(n)) % long(n))]; };
  const long first = f.closed ? 0 : 2;
  const long last = f.closed ? long(n) - 1 : long(n) - 3;
  for (long i = first; i <= last; ++i)
    q[std::size_t(i)] -= c * (at(i - 2) - 4.0 * at(i - 1) + 6.0 * at(i) - 4.0 * at(i + 1) + at(i + 2));
}

} // namespace tf
