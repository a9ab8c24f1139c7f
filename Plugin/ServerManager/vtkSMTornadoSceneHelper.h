/**
 * @class vtkSMTornadoSceneHelper
 * @brief Loads a TwisterForge scene file into a Tornado proxy's properties.
 *
 * The Tornado proxy (Plugin/TwisterForge.xml.in) names this class as its
 * `<InitializationHelper>`. A scene file never overrides the properties behind their back
 * (Documentation/user-guide.md, "Scene files"): it is loaded INTO them, so that the panel and
 * pvpython show the file's values and every one stays editable.
 *
 * - When the proxy is created with a Scene File (File > Open on a scene .json, pvpython
 *   `OpenDataFile("scene.json")` or `Tornado(SceneFile=...)`), PostInitializeProxy() sets every
 *   scene-key property, the core points and the keyframes from the file (a key the file leaves
 *   out: its default), and Funnel Profile Preset to the Keyframes table. A property given
 *   explicitly at creation (`Tornado(SceneFile=f, CoreCirculation=3e4)`) keeps its value.
 * - Later, whenever the proxy is pushed (Apply in the GUI, any property set in pvpython) with a
 *   Scene File other than the one last loaded, that file is loaded the same way (all
 *   properties) and pushed.
 *
 * The file is read on the server (the VTK object's GetSceneFileJson, information property
 * SceneFileJson), so this works in client-server sessions too. A file that cannot be loaded
 * leaves the properties as they are; the source reports the error on every update.
 */
#ifndef vtkSMTornadoSceneHelper_h
#define vtkSMTornadoSceneHelper_h

#include "TwisterForgeServerManagerModule.h" // for export macro
#include "vtkSMProxyInitializationHelper.h"

#include <string> // for std::string

class vtkSMProxy;

class TWISTERFORGESERVERMANAGER_EXPORT vtkSMTornadoSceneHelper
  : public vtkSMProxyInitializationHelper {
public:
  static vtkSMTornadoSceneHelper *New();
  vtkTypeMacro(vtkSMTornadoSceneHelper, vtkSMProxyInitializationHelper);
  void PrintSelf(ostream &os, vtkIndent indent) override;

  void PostInitializeProxy(vtkSMProxy *proxy, vtkPVXMLElement *xml,
                           vtkMTimeType initializationTimeStamp) override;

  /// Sets the properties of the Tornado `proxy` from the scene file named by its SceneFile
  /// property, leaving those modified after `keepAfter` (0: none kept). Returns whether the
  /// file was loaded (false: no file, or one that cannot be loaded; nothing changed).
  static bool LoadSceneIntoProperties(vtkSMProxy *proxy, vtkMTimeType keepAfter);

protected:
  vtkSMTornadoSceneHelper();
  ~vtkSMTornadoSceneHelper() override;

private:
  vtkSMTornadoSceneHelper(const vtkSMTornadoSceneHelper &) = delete;
  void operator=(const vtkSMTornadoSceneHelper &) = delete;
};

#endif
