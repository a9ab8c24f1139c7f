// TwisterForge GUI: what a Tornado looks like after its first Apply (Documentation/
// user-guide.md, "In the ParaView GUI"). ParaView's Apply shows every output port with its
// default representation; the XML hints of Plugin/TwisterForge.xml.in pick the
// representation types they can (Point Gaussian for Particles, 3D Glyphs for Glyphs, a Line
// Chart View for Profile). The rest is done here, once, when a Tornado made in the GUI
// (Sources menu, File > Open) is applied for the first time: its render views get the one
// look, twisterforge.look.apply_look (Plugin/twisterforge/look.py, run by ParaView's Python;
// the demo and the museum use the same), and the Profile's Line Chart View its x axis
// ArcLength. Where ParaView has no Python (or TWISTERFORGE_LOOK=cxx) a C++ styling with the
// same representations stands in, without the sky and the annotations:
//   Core      Surface, lines rendered as tubes, coloured by Velocity magnitude (the speed)
//   Particles Point Gaussian spheres coloured by Age
//   Funnel    translucent, one colour
//   Glyphs    arrows along Velocity, sized and coloured by Speed
//   Profile   Line Chart View, x axis ArcLength (z along the core), y Radius
//   Terrain   coloured by Elevation
//   Debris    points drawn as spheres coloured by Speed
//   Solids    surfaces of one wood colour
// and the camera looks at the tornado from the side, z up, the whole tornado in view; the
// render view is left the active one.
// Sources made from Python (paraview.simple) are left as their script styles them.
#pragma once

#include <QObject>

class pqPipelineSource;
class pqServerManagerModelItem;

class pqTwisterForgeDisplayBehavior : public QObject {
  Q_OBJECT

public:
  explicit pqTwisterForgeDisplayBehavior(QObject *parent = nullptr);

  /// Whether the source is a Tornado (its VTK class is vtkTornadoSource).
  static bool isTornado(pqPipelineSource *source);
  /// Styles every representation of the Tornado's outputs and frames its render views, as
  /// listed above. Called on the first Apply; safe to call again.
  static void showTornado(pqPipelineSource *tornado);

private Q_SLOTS:
  void onSourceCreated(pqPipelineSource *source);
  void onModifiedStateChanged(pqServerManagerModelItem *item);

private:
  Q_DISABLE_COPY(pqTwisterForgeDisplayBehavior)
};
