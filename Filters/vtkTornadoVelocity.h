/**
 * @class vtkTornadoVelocity
 * @brief Samples the TwisterForge funnel flow at the points of any dataset.
 *
 * Adds point arrays Velocity, Speed, StreamFunction, RadialDistance (r, the distance from the
 * core's axis) and ArcLength (z, along the core from its base) — the flow of
 * theory.md §3 around the tornado's curved core at the pipeline time, the ambient wind at that
 * time included (theory.md §3.3: the wind carries the whole tornado) — to a copy
 * of the input, so that ParaView's Stream Tracer, Particle Tracer, Glyph, Contour and volume
 * rendering work on a sampled grid.
 *
 * The tornado comes from one of:
 * - input port 1 ("Tornado", optional): the Core output of a Tornado source, which carries its
 *   scene (field data "Scene") and the core at the requested time — nothing is recomputed;
 * - the SceneFile property: the filter runs that scene itself to the requested time (forward
 *   in time it continues from its cached state).
 *
 * Errors (no tornado given, a bad scene, a closed core without funnel) are reported with
 * vtkErrorMacro and the output is left empty.
 *
 * Input points with a NaN or infinite coordinate are not an error: they are kept, their
 * Velocity, Speed, StreamFunction, RadialDistance and ArcLength are NaN (ParaView shows them in the colour map's
 * NaN colour and leaves them out of data ranges), and one vtkWarningMacro names how many of
 * the input's points they are.
 */
#ifndef vtkTornadoVelocity_h
#define vtkTornadoVelocity_h

#include "TwisterForgeFiltersModule.h" // for export macro
#include "vtkPassInputTypeAlgorithm.h"

#include <memory> // for std::unique_ptr
#include <string> // for std::string

namespace tf {
class TornadoSimulation;
}

class TWISTERFORGEFILTERS_EXPORT vtkTornadoVelocity : public vtkPassInputTypeAlgorithm {
public:
  static vtkTornadoVelocity *New();
  vtkTypeMacro(vtkTornadoVelocity, vtkPassInputTypeAlgorithm);
  void PrintSelf(ostream &os, vtkIndent indent) override;

  ///@{
  /// A scene file, used when input port 1 is not connected.
  vtkSetStdStringFromCharMacro(SceneFile);
  vtkGetCharFromStdStringMacro(SceneFile);
  ///@}

  /// Connects the Tornado source's Core output (optional second input).
  void SetTornadoConnection(vtkAlgorithmOutput *output) { this->SetInputConnection(1, output); }

protected:
  vtkTornadoVelocity();
  ~vtkTornadoVelocity() override;

  int FillInputPortInformation(int port, vtkInformation *info) override;
  int RequestInformation(vtkInformation *, vtkInformationVector **,
                         vtkInformationVector *) override;
  int RequestData(vtkInformation *, vtkInformationVector **, vtkInformationVector *) override;

  std::string SceneFile;

private:
  /// The warning for `nonFinite` (> 0) input points with a NaN or infinite coordinate.
  void WarnNonFinitePoints(vtkIdType nonFinite, vtkIdType total);

  vtkTornadoVelocity(const vtkTornadoVelocity &) = delete;
  void operator=(const vtkTornadoVelocity &) = delete;

  std::unique_ptr<tf::TornadoSimulation> Simulation;
  std::string SimulationScene;
};

#endif
