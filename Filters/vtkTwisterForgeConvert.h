/**
 * @file vtkTwisterForgeConvert.h
 * @brief Engine state → vtkPolyData, shared by the Tornado source and the command line.
 *
 * The one place where engine outputs become VTK data, so that the ParaView source, pvpython
 * and the twisterforge program write the same arrays (Documentation/theory.md, "Outputs").
 * Every function reports a failure by throwing tf::Error (Kernels/Error.h).
 */
#ifndef vtkTwisterForgeConvert_h
#define vtkTwisterForgeConvert_h

#include "TwisterForgeFiltersModule.h" // for export macro
#include "vtkType.h"                  // for vtkIdType

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

class vtkDataObject;
class vtkDataSet;
class vtkImageData;
class vtkPolyData;
class vtkTable;

namespace tf {
class DensitySplatter;
class TerrainSurface;
class TornadoSimulation;
struct FlowField;
struct Scene;
struct TerrainOptions;
struct TerrainSamples;
struct SolidPiece;
}

namespace tfvtk {

/// The core filament at the simulation's current time: a polyline with point arrays
/// Velocity, Curvature, Tangent, Normal, Binormal, ArcLength and field data Circulation,
/// CoreRadius, Time, Scene (the run's scene as JSON, which TornadoVelocity reads back) and
/// CorePoints (the polyline's points, 3 components: what pieces other than the first keep).
TWISTERFORGEFILTERS_EXPORT void CoreToPolyData(tf::TornadoSimulation &simulation,
                                               vtkPolyData *output);

/// Stores the value ranges of `data`'s arrays (a data set's points, point and cell data; a
/// table's rows) in each array's range cache (vtkDataArray::PER_COMPONENT and
/// PER_FINITE_COMPONENT, and for a double array of several components its L2-norm ranges), as
/// vtkDataArray::GetRange and GetFiniteRange would compute them: ParaView's data information,
/// which the GUI gathers after every update, then reads them instead of computing them (VTK
/// does so in one thread at ~20 ns a value: 0.16 s for the Density's 128³ grid, 0.09 s for 1e5
/// particles). Only arrays of the standard memory layout whose values are all finite and that
/// have no cached range yet; any other is left to VTK (a later Modified() drops the cache).
TWISTERFORGEFILTERS_EXPORT void CacheArrayRanges(vtkDataObject *data);
/// Sets the field data Scene of `output` to `scene` as JSON (a scene-file document).
TWISTERFORGEFILTERS_EXPORT void SetSceneField(vtkDataObject *output, const tf::Scene &scene);

/// The particles: one vertex each, point arrays Velocity, Speed, StreamFunction, ParticleId,
/// Age, RadialDistance, ArcLength, Kind (0 dust, 1 condensation, 2 flame, 3 smoke), and in a
/// run with a fire Temperature (K) and Flame (0..1) (Documentation/theory.md, "Outputs",
/// §4.7); field data Time. Empty for a scene without funnel.
TWISTERFORGEFILTERS_EXPORT void ParticlesToPolyData(tf::TornadoSimulation &simulation,
                                                    vtkPolyData *output);

/// The particles' number density (Documentation/theory.md §4.5): an image of `resolution`
/// points an axis over the simulation's densityBox(), point arrays CondensationDensity (the
/// active scalars) and DustDensity (particles per m³), field data Time, CondensationCount and
/// DustCount (the particles splatted). Empty for a scene without funnel or resolution 0.
/// `sum` (may be empty): the element-wise global sum over the pieces of a partitioned run (MPI
/// ranks; tf::DensitySplatter::splat): each piece splats its own particles on the whole grid
/// and the integer grids are summed, so that every piece gets the whole run's grid, bit for bit
/// the serial run's. Every piece must then call this together (Documentation/parallel.md, "The
/// Density port").
TWISTERFORGEFILTERS_EXPORT void DensityToImageData(
  tf::TornadoSimulation &simulation, int resolution, tf::DensitySplatter &splatter,
  vtkImageData *output, const std::function<void(std::int64_t *, int)> &sum = nullptr);

/// Keeps of a Particles output the particles of piece `piece` of `pieces` (ParticleId mod
/// pieces == piece): for a piece request that is not split over MPI ranks.
TWISTERFORGEFILTERS_EXPORT void KeepParticlesOfPiece(vtkPolyData *particles, int piece,
                                                     int pieces);

/// The funnel surface r = f(z) swept around the curved core (quads), point arrays
/// StreamFunction, Velocity, ArcLength (along the core, of the point's ring); field data Time.
TWISTERFORGEFILTERS_EXPORT void FunnelToPolyData(tf::TornadoSimulation &simulation,
                                                 vtkPolyData *output);

/// Velocity glyph samples around the core (vertices), point arrays Velocity, Speed.
TWISTERFORGEFILTERS_EXPORT void GlyphsToPolyData(tf::TornadoSimulation &simulation,
                                                 vtkPolyData *output);

/// The profile table: column ArcLength (z, uniform over the keyframes' z range) and one radius
/// column per keyframe ("Radius keyframe i (t = … s)") plus "Radius" (the profile now), for a
/// Line Chart View.
TWISTERFORGEFILTERS_EXPORT void ProfileToTable(tf::TornadoSimulation &simulation,
                                               vtkTable *output, int samples = 200);

/// The debris: one vertex per piece, point arrays Velocity, Speed, Mass, Size,
/// DebrisId, Age; field data Time. Empty for a scene without debris.
TWISTERFORGEFILTERS_EXPORT void DebrisToPolyData(tf::TornadoSimulation &simulation,
                                                 vtkPolyData *output);

/// The solids: every piece's triangles where the piece is now; point arrays
/// PieceId, Velocity, Broken and cell arrays PieceId, Broken (1 once a joint of the piece has
/// broken); field data Time. Empty for a scene without solids.
TWISTERFORGEFILTERS_EXPORT void SolidsToPolyData(tf::TornadoSimulation &simulation,
                                                 vtkPolyData *output);

/// The separate pieces of a vtkPolyData (the Solids input, a solids.file): its polygons as
/// triangles (fans) with, when it has an integer cell array "PieceId", their polygon's id;
/// tf::splitSolidPieces (Bodies/SolidPieces.h) welds coincident points and groups them by id,
/// or into connected components without ids. Throws tf::Error when there are no polygons or
/// an id is negative or not an integer.
TWISTERFORGEFILTERS_EXPORT std::vector<tf::SolidPiece> PiecesFromPolyData(vtkPolyData *input);

/// Reads the pieces of a solids.file (.vtp) with PiecesFromPolyData. Throws tf::Error naming
/// solids.file.
TWISTERFORGEFILTERS_EXPORT std::vector<tf::SolidPiece> ReadSolidPieces(const std::string &path);

/// Adds point arrays Velocity, Speed, StreamFunction, RadialDistance (r, from the core's
/// axis) and ArcLength (z, along the core) of `flow` at the points of `dataset` (its own point
/// data, replacing arrays of those names). A point with a NaN or infinite coordinate gets NaN
/// in all five arrays; returns the number of such points.
TWISTERFORGEFILTERS_EXPORT vtkIdType AddFlowArrays(const tf::FlowField &flow,
                                                   vtkDataSet *dataset);

/// The terrain surface (Tornado's output port 5, Documentation/theory.md): for a heightfield
/// the TIN (triangles; a series: at the simulation's time) with point arrays Elevation (z) and Normals (the smooth vertex
/// normals); for a plane the square patch tf::planePatch (Terrain/PlanePatch.h) around the
/// core's base, 4 × the core's initial length wide, with the same arrays.
TWISTERFORGEFILTERS_EXPORT void TerrainToPolyData(const tf::TornadoSimulation &simulation,
                                                  vtkPolyData *output);

/// A terrain from a VTK data object (the Tornado's Terrain input, or a file read below):
///  * vtkImageData, 2D in xy (dimensions nx × ny × 1, nx, ny >= 2): the point array named
///    `arrayName` (or, when the image has no such point array, a cell array of that name,
///    sampled at the cell centres) gives the elevation of each sample; origin and spacing
///    place them;
///  * any other vtkPointSet (vtkPolyData of points or of a surface, unstructured grid...):
///    its points are the samples, (x, y, z) as they are.
/// `what` names the source in messages ("Terrain input", "terrain.file "dem.vti"").
/// Throws tf::Error naming the problem (a missing array, NaN elevations, a 1 × N or 3D image,
/// no points, a wrong data type).
TWISTERFORGEFILTERS_EXPORT std::shared_ptr<const tf::TerrainSurface>
TerrainFromDataObject(vtkDataObject *data, const std::string &arrayName,
                      const tf::TerrainOptions &options, const std::string &what);

/// The samples of TerrainFromDataObject, not yet triangulated (one frame of a series).
TWISTERFORGEFILTERS_EXPORT tf::TerrainSamples
TerrainSamplesFromDataObject(vtkDataObject *data, const std::string &arrayName,
                             const std::string &what);

/// The terrain of a scene's terrain.file: .vti (vtkXMLImageDataReader), .vtp
/// (vtkXMLPolyDataReader), .csv (the engine's reader) or a file-series description
/// NAME.vti.series (Terrain/TerrainSeries.h: every entry a .vti read as above, all on one grid,
/// times strictly increasing; a terrain that moves, theory.md §5.11). Null for a plane
/// terrain. Throws tf::Error naming terrain.file (and the entry of a series).
TWISTERFORGEFILTERS_EXPORT std::shared_ptr<const tf::TerrainSurface>
ReadTerrain(const tf::Scene &scene);

/// Reads and validates a scene file. Throws tf::Error (any other failure of the reader
/// becomes one naming the file).
TWISTERFORGEFILTERS_EXPORT tf::Scene LoadScene(const std::string &path);

} // namespace tfvtk

#endif
