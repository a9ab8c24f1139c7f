/**
 * @file vtkTwisterForgeConvert.h
 * @brief Engine state → vtkPolyData, shared by the Tornado source and the command line.
 *
 * The one place where engine outputs become VTK data, so that the ParaView source, pvpython
 * and the twisterforge program write the same arrays (SPEC §6).
 */
#ifndef vtkTwisterForgeConvert_h
#define vtkTwisterForgeConvert_h

#include "TwisterForgeFiltersModule.h" // for export macro

#include <string>

class vtkPolyData;

namespace tf {
class TornadoSimulation;
struct Scene;
}

namespace tfvtk {

/// The core filament at the simulation's current time: a polyline with point arrays
/// Velocity, Curvature, Tangent, Normal, Binormal, ArcLength and field data Circulation,
/// CoreRadius, Time.
TWISTERFORGEFILTERS_EXPORT void CoreToPolyData(tf::TornadoSimulation &simulation,
                                               vtkPolyData *output);

/// Reads and validates a scene file; on failure returns false and sets `error`.
TWISTERFORGEFILTERS_EXPORT bool LoadScene(const std::string &path, tf::Scene &scene,
                                          std::string &error);

} // namespace tfvtk

#endif
