/**
 * @class vtkTornadoSource
 * @brief The TwisterForge tornado, as a time-dependent VTK source.
 *
 * Builds a tornado from a scene (Documentation/scene-file.md) — this source's own properties,
 * which carry the scene keys' names and defaults — and produces it at the requested time. A
 * scene file is loaded INTO the properties (SetSceneFile, or in ParaView the server-manager
 * helper vtkSMTornadoSceneHelper on File > Open / SceneFile): it never overrides them behind
 * their back, and every property stays editable.
 *
 * Output ports (Documentation/theory.md, outputs):
 *   0 "Core": the vortex filament (polyline) with point arrays Velocity, Curvature, Tangent,
 *     Normal, Binormal, ArcLength and field data Circulation, CoreRadius, Time, Scene (JSON)
 *     and CorePoints (the polyline again: what pieces other than the first keep);
 *   1 "Particles": vertices with Velocity, Speed, StreamFunction, ParticleId, Age,
 *     RadialDistance, ArcLength, Kind (0 dust, 1 condensation, 2 flame, 3 smoke), and with a
 *     fire Temperature (K) and Flame (0..1);
 *   2 "Funnel": the profile swept around the curved core, with StreamFunction, Velocity, ArcLength;
 *   3 "Glyphs": velocity samples around the core (Velocity, Speed), ready for Glyph;
 *   4 "Profile": a vtkTable (ArcLength, the radius of every keyframe, Radius keyframe i, and
 *     Radius, the current profile's);
 *   5 "Terrain": the ground surface (the TIN of a heightfield, or a square of the plane) with
 *     point arrays Elevation and Normals;
 *   6 "Debris": vertices with Velocity, Speed, Mass, Size, DebrisId, Age;
 *   7 "Solids": the solid pieces' triangles where they are now, with point arrays PieceId,
 *     Velocity, Broken and cell arrays PieceId, Broken;
 *   8 "Density": a vtkImageData of particles.density_resolution points an axis over the
 *     particles' domain, point arrays CondensationDensity and DustDensity (particles per m³,
 *     splatted with the quadratic B-spline: theory.md §4.5); empty for resolution 0. On MPI
 *     ranks the ranks' grids are summed: piece 0 holds the whole run's grid, bit for bit the
 *     serial one, the other pieces only its field data.
 *
 * Input ports, all optional:
 *   0 "Terrain": a 2D vtkImageData with an elevation array (selected with
 *     SetInputArrayToProcess(0, ...) / the Elevation Array property; default terrain.array) or
 *     a vtkPointSet whose points are (x, y, z) samples. When connected and the terrain is a
 *     heightfield (TerrainType 1, or the scene file's terrain.type), it is the terrain's
 *     surface and terrain.file is not read; a plane terrain ignores it (pvpython's
 *     simple.Tornado() connects the active source to this port by default: that changes
 *     nothing for a plane). For a heightfield it is taken at one time: an input with time
 *     steps is asked for its first (RequestUpdateExtent); a terrain that moves is a
 *     terrain.file .vti.series;
 *   1 "Solids" (a vtkPolyData of separate pieces: a cell array PieceId, or connected
 *     components; they replace the scene's solids.source);
 *   2 "DebrisSeeds" (a point set: one debris piece at each point, instead of the emission
 *     disk).
 *
 * Time: frame k is at t = k · time.frame_interval for k in [0, time.frames); TIME_STEPS and TIME_RANGE
 * are announced, UPDATE_TIME_STEP is honoured (the nearest frame). Asking for a later frame
 * continues from the cached state; an earlier frame restarts from the latest checkpoint before
 * it (TornadoSimulation); any change of the scene rebuilds the run.
 *
 * Pieces (ParaView's distributed engine, Documentation/parallel.md): any piece can be asked
 * for. Every piece computes the same core; the particles are split by ParticleId mod pieces
 * (each rank advects its own, the cap counted over all ranks by an MPI sum); the Core,
 * Funnel, Glyphs and Profile geometry is in piece 0 only, the other pieces keep their field
 * data (Scene, Circulation, CoreRadius, Time, CorePoints), so a merge has no duplicates.
 *
 * Progress and abort: UpdateProgress is called before every substep (ParaView's progress bar);
 * AbortExecute (ParaView's Abort button, or the container's) stops the advance at once: the
 * outputs then show the state reached (one substep for every output, field data Lagging = 1),
 * the abort is cleared, and the next update resumes from that state bit for bit. With a
 * ParticleTimeBudget the core comes first (SetParticleTimeBudget). On MPI ranks both decisions
 * are collective (Documentation/parallel.md, "Abort and the time budget").
 *
 * Errors (a bad scene value, an unreadable file, a filament blow-up) are reported with
 * vtkErrorMacro naming the scene key, and the output is left empty.
 */
#ifndef vtkTornadoSource_h
#define vtkTornadoSource_h

#include "TwisterForgeFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"
#include "vtkSmartPointer.h" // for vtkSmartPointer

#include <chrono>           // for std::chrono::steady_clock
#include <functional>       // for std::function
#include <initializer_list> // for std::initializer_list
#include <memory> // for std::unique_ptr
#include <string> // for std::string
#include <vector> // for std::vector

namespace tf {
class DensitySplatter;
enum class KeyType;
struct KeyValue;
class TerrainSurface;
class TornadoSimulation;
struct Scene;
}

class vtkImageData;

class TWISTERFORGEFILTERS_EXPORT vtkTornadoSource : public vtkPolyDataAlgorithm {
public:
  static vtkTornadoSource *New();
  vtkTypeMacro(vtkTornadoSource, vtkPolyDataAlgorithm);
  void PrintSelf(ostream &os, vtkIndent indent) override;

  ///@{
  /// A scene file (JSON, Documentation/scene-file.md) loaded into the properties.
  /// SetSceneFile(path) (C++): when the name changes, every scene key, the core points and the
  /// keyframes take the file's values (a key it leaves out its default; relative file paths are
  /// resolved against its folder; Funnel Profile Preset goes back to the Keyframes table); later
  /// setters edit them. SetSceneFileName(path) (ParaView's Scene File property) only records the
  /// name and checks that the file loads: the server-manager layer copies the file's values
  /// (GetSceneFileJson) into the proxy's properties, which ParaView pushes in an order of its
  /// own. A file that cannot be loaded is an error (naming the file and the key) reported on
  /// every update, with the outputs empty, until the name is changed or cleared. Empty by
  /// default.
  void SetSceneFile(const char *path);
  void SetSceneFileName(const char *path);
  const char *GetSceneFile() const { return this->SceneFile.c_str(); }
  /// The scene of the file named by SceneFile, read now, as a scene document with every key that
  /// applies (file paths absolute); empty when no file is named or it cannot be loaded (then
  /// the error is reported).
  const char *GetSceneFileJson();
  ///@}

  ///@{
  /// The scene keys (Kernels/Scene/SceneKeys.h: every key with its property, range and
  /// default) are set through their path, e.g. SetSceneNumber("core.circulation", 2e4): the
  /// plug-in's XML, generated from that table, gives each property the key as the command's
  /// first argument. Integer sets Integer, Boolean (0/1) and Choice keys (the choice's index).
  /// SetSceneKeyGiven sets whether a key that may be left out (debris.emit_center) is given.
  /// A value is not checked here: the scene is validated as a whole on update, and an error
  /// names the key and its property. An unknown key, or one of another type, is an error.
  void SetSceneNumber(const char *key, double value);
  void SetSceneInteger(const char *key, int value);
  void SetSceneVector(const char *key, double x, double y, double z);
  void SetSceneString(const char *key, const char *value);
  void SetSceneKeyGiven(const char *key, int given);
  double GetSceneNumber(const char *key) const;
  int GetSceneInteger(const char *key) const;
  ///@}

  ///@{
  /// core.points: the control points of the initial core, base first.
  void AddCorePoint(double x, double y, double z);
  void RemoveAllCorePoints();
  int GetNumberOfCorePoints() const;
  ///@}

  ///@{
  /// funnel.keyframes as (time, z, r) triples: consecutive triples with the same time form
  /// one keyframe's profile.
  void AddKeyframePoint(double time, double z, double r);
  void RemoveAllKeyframePoints();
  ///@}

  ///@{
  /// core.wind in its list form, as (time, x, y, z) rows, times strictly increasing (blended
  /// in time like the profiles, theory.md §3.3). No rows: the constant CoreWind vector.
  void AddWindKeyframe(double time, double x, double y, double z);
  void RemoveAllWindKeyframes();
  ///@}

  ///@{
  /// Save (Documentation/user-guide.md, "Saving a scene"): SaveScene() writes the scene in
  /// effect — the one the properties describe (a loaded Scene File's values included) — as
  /// a version-1 scene file to SaveSceneFile (the GUI's Save Scene button; from pvpython
  /// `source.SaveSceneFile = path; source.InvokeCommand("SaveScene")`); SaveSceneAs(path)
  /// writes it to `path` (C++). The file reads back to the same tornado, bit for bit.
  /// Both return 1 on success; on failure (an invalid scene, an unwritable file) they report
  /// the error with vtkErrorMacro, leave any existing file as it was and return 0. Setting
  /// SaveSceneFile does not modify the source (the tornado is not recomputed).
  void SetSaveSceneFile(const char *path);
  const char *GetSaveSceneFile() const { return this->SaveSceneFile.c_str(); }
  int SaveScene();
  int SaveSceneAs(const char *path);
  /// The scene in effect as a scene-file document (JSON); empty after an error.
  std::string GetSceneAsJson();
  ///@}

  ///@{
  /// Profile preset (Documentation/user-guide.md, "Funnel profiles"): 0 = the Keyframes table
  /// (default); 1..7 = the engine's presets cone, v, wedge, cylinder, hourglass, c_shape,
  /// shtern (Kernels/Funnel/ProfilePresets.h). A preset replaces the table by one keyframe at t = 0,
  /// r = f(z) of that shape from z = 0 to PresetHeight (m), r(0) = PresetBaseRadius (m).
  /// Save Scene writes the preset's points as keyframes.
  vtkSetMacro(FunnelProfilePreset, int);
  vtkGetMacro(FunnelProfilePreset, int);
  vtkSetMacro(FunnelPresetHeight, double);
  vtkGetMacro(FunnelPresetHeight, double);
  vtkSetMacro(FunnelPresetBaseRadius, double);
  vtkGetMacro(FunnelPresetBaseRadius, double);
  ///@}

  ///@{
  /// Responsive editing (Documentation/user-guide.md, "Responsive editing"): the most wall time
  /// (s) one update spends on the particles, debris and solids; 0 (default): no limit, every
  /// output is at the requested time. With a budget, the core comes first (a core-only run,
  /// cheap: the core does not depend on the particles), so Core, Funnel, Glyphs, Profile and
  /// Terrain are always at the requested time; when the particles' advance passes the budget it
  /// stops at the last whole frame reached, and Particles, Debris and Solids show that frame
  /// (their field data Time), with the field data Lagging = 1 on every output. The next update
  /// continues from there: ResumeParticles() (pvpython: InvokeCommand("ResumeParticles")) asks
  /// for one while the outputs lag; a partitioned run decides to stop on all ranks together.
  vtkSetMacro(ParticleTimeBudget, double);
  vtkGetMacro(ParticleTimeBudget, double);
  /// Responsive editing's parts (Documentation/user-guide.md, "Responsive editing"): with a
  /// budget, when an edit restarts the particles and they would need several updates to reach
  /// the requested time, they are computed in parts, every P-th particle (by ParticleId) at a
  /// time, each part alone from t = 0 to the time: the Particles then show the parts done, at
  /// the requested time and exactly where the whole run puts them, while the others follow
  /// (field data ParticleShare = the fraction shown). 0 (default): P chosen from the measured
  /// speed, at most 16 (parts of about one budget each, so that the first is at the time in the
  /// first update; none when one budget suffices);
  /// 1: never in parts; P >= 2: always P parts. Not used when the cap could bind before the
  /// time (the parts would need each other's counts), on MPI ranks, or with solids or inputs.
  vtkSetMacro(ParticleParts, int);
  vtkGetMacro(ParticleParts, int);
  /// How many core-only runs the budget has built so far: an edit of the particles, debris or
  /// solids keeps the core's run (the core does not feel them), any other edit builds a new one.
  unsigned long GetCoreRunCount() const { return this->CoreSimulationGeneration; }
  /// Whether the last update's Particles (Debris, Solids) lag behind the requested time.
  int GetParticlesLagging() const { return this->ParticlesLagging ? 1 : 0; }
  /// The last update's particle state, as its outputs' field data give it, in six numbers:
  /// {valid, Lagging, the Core's Time, the Particles' Time, ParticleProgress, ParticleShare};
  /// valid is 0 (and the rest 0) before the first update and after one that failed (empty
  /// outputs). The information property ParticleState: what the GUI polls while it follows
  /// lagging particles, a few numbers from the server instead of an output's data
  /// information.
  vtkGetVector6Macro(ParticleState, double);
  /// Marks the source modified while the particles lag, so that the next update continues them.
  void ResumeParticles();
  ///@}

protected:
  vtkTornadoSource();
  ~vtkTornadoSource() override;

  int RequestInformation(vtkInformation *, vtkInformationVector **,
                         vtkInformationVector *) override;
  int RequestData(vtkInformation *, vtkInformationVector **, vtkInformationVector *) override;
  /// A heightfield's Terrain input is static: one with time steps (a .vti.series reader) is
  /// asked for its first time step whatever time the outputs are asked for.
  int RequestUpdateExtent(vtkInformation *, vtkInformationVector **,
                          vtkInformationVector *) override;
  int FillOutputPortInformation(int port, vtkInformation *info) override;
  int FillInputPortInformation(int port, vtkInformation *info) override;

  /// The generic setters' one path: the key's descriptor (an error for an unknown key or one
  /// of another type), its value changed by `change` (false: unchanged), set, Modified().
  void UpdateSceneKey(const char *path, std::initializer_list<tf::KeyType> types,
                      const char *setter, const std::function<bool(tf::KeyValue &)> &change);

  /// The terrain for `scene`: from the Terrain input when connected (the scene then becomes a
  /// heightfield), else the scene's file; cached while neither changes. Throws tf::Error.
  std::shared_ptr<const tf::TerrainSurface> CurrentTerrain(tf::Scene &scene,
                                                           vtkInformationVector **inputVector);

  /// The scene in effect: the properties'. False (and `error`) when the Scene File could not be
  /// loaded or the scene fails validation.
  bool CurrentScene(tf::Scene &scene, std::string &error);

  /// Makes the cached simulation match `scene`, its terrain and the piece `piece` of `pieces`
  /// asked for, rebuilding it only when one of them changed.
  bool PrepareSimulation(const tf::Scene &scene,
                         const std::shared_ptr<const tf::TerrainSurface> &terrain, int piece,
                         int pieces, std::string &error);
  /// Makes the core-only run (CoreSimulation) match the scene of Simulation.
  bool PrepareCoreSimulation(const tf::Scene &scene,
                             const std::shared_ptr<const tf::TerrainSurface> &terrain,
                             std::string &error);
  /// Hands the optional Solids and DebrisSeeds inputs (and a solids.file) to the simulation
  /// when they changed.
  bool PrepareBodies(const tf::Scene &scene, vtkInformationVector **inputVector,
                     std::string &error);

  std::string SceneFile;
  std::string SceneFileError; // why SceneFile could not be loaded (empty: it loads, or none)
  std::string SceneFileJson;  // GetSceneFileJson's result
  /// Loads SceneFile into `scene`; false (and `error`) when it cannot be loaded.
  bool LoadSceneFile(tf::Scene &scene, std::string &error) const;
  /// The scene the properties describe (core points and keyframes included).
  std::unique_ptr<tf::Scene> Properties;

private:
  vtkTornadoSource(const vtkTornadoSource &) = delete;
  void operator=(const vtkTornadoSource &) = delete;

  std::unique_ptr<tf::TornadoSimulation> Simulation;
  std::unique_ptr<tf::DensitySplatter> Splatter; // the Density output's grid (kept: no allocation)
  vtkSmartPointer<vtkImageData> DensityImage; // the Density of DensityState (on MPI ranks, the sum)
  std::string DensityState; // the run, its substep and the resolution DensityImage is of
  std::vector<vtkTypeInt64> DensitySumBuffer; // the ranks' sum of the grid's nonzero blocks
  void UpdateDensity(tf::TornadoSimulation &simulation, int resolution);
  unsigned long SimulationGeneration = 0; // counts the runs Simulation was built as
  std::string LastRequest; // the last update's request (RequestKey): a repeat does not advance
  std::string RequestKey(int frame, int piece, int pieces);
  /// Responsive editing: the core-only run (the scene without particles, debris or solids) whose
  /// core, funnel and profile are shown while the particles lag; its scene key (Simulation's).
  std::unique_ptr<tf::TornadoSimulation> CoreSimulation;
  std::string CoreSimulationScene; // CoreRunKey of the scene it was built for
  unsigned long CoreSimulationGeneration = 0; // counts the core-only runs built
  /// The key of the core-only run: the scene without its particles, debris and solids, and the
  /// terrain (an edit of what the core does not feel keeps the run and its history).
  std::string CoreRunKey(const tf::Scene &scene) const;
  double ParticleTimeBudget = 0.0; // s; 0: none
  bool ParticlesLagging = false;
  double ParticleState[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}; // GetParticleState's
  int ParticleParts = 0; // 0: automatic, 1: never, P: P parts
  /// The particles in parts (ParticleParts): the parts' runs, those done, the run shown.
  struct Parts;
  std::unique_ptr<Parts> PartRuns;
  unsigned long NoPartsGeneration = 0; // the run whose parts an earlier time ended: no more
  /// The number of parts for the particles of `simulation` (at t = 0) to reach `frame` within
  /// about one budget each (ParticleParts), or 1.
  int ChooseParts(const tf::Scene &scene, int frame) const;
  /// Advances the parts within the budget; false when they cannot be used (the cap could
  /// bind: the run continues whole). `withinBudget` is the update's budget.
  bool AdvanceParts(const tf::Scene &scene,
                    const std::shared_ptr<const tf::TerrainSurface> &terrain, int frame,
                    const std::function<bool(double)> &progress,
                    const std::function<bool(int)> &withinBudget);
  /// Whether ParticleTimeBudget and ParticleParts are in range; `error` names the one that is
  /// not, and its range.
  bool CheckResponsiveProperties(std::string &error) const;
  /// The run whose particles (debris, solids) the outputs show.
  tf::TornadoSimulation &ShownRun();
  /// Sets ParticleFrameSeconds from an advance of `frames` frames begun at `started` over
  /// `particleFrames` particle-frames, `coreFrameSeconds` a frame being the core's (not when
  /// too few to tell).
  void MeasureParticles(std::chrono::steady_clock::time_point started, int frames,
                        double particleFrames, double coreFrameSeconds);
  /// The core's time a frame in a part: 0 when the parts replay the core-only run's tape.
  double PartCoreFrameSeconds() const;
  /// Measured on this machine, for ChooseParts: the wall time of a frame of the core-only run
  /// and of one particle for one frame (s).
  double CoreFrameSeconds = 1e-3;
  double ParticleFrameSeconds = 3e-7;
  /// Whether ParaView asked this algorithm (or its container) to abort; unlike CheckAbort() it
  /// does not make the executive empty the outputs (they are left consistent instead).
  bool AbortRequested();
  std::string SaveSceneFile; // Save: where SaveScene() writes
  int FunnelProfilePreset = 0;         // Profile preset: 0 = the Keyframes table
  double FunnelPresetHeight = 1000.0;  // m
  double FunnelPresetBaseRadius = 40.0; // m
  std::string SimulationScene; // the scene of Simulation, as JSON (its terrain and piece)
  bool ParticlesPartitioned = false; // Simulation owns one piece's particles (MPI ranks)
  std::shared_ptr<const tf::TerrainSurface> Terrain; // the terrain of Simulation (or null)
  std::string TerrainKey; // what Terrain was built from (file or input, array, error)
  std::string SimulationBodies; // the inputs handed to Simulation (their MTimes, solids.file)
};

#endif
