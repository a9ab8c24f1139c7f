#include "vtkSMTornadoSceneHelper.h"

#include "Error.h"
#include "Scene/Scene.h"
#include "Scene/SceneKeys.h"

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkSMProperty.h>
#include <vtkSMPropertyHelper.h>
#include <vtkSMProxy.h>
#include <vtkSMSourceProxy.h>
#include <vtkWeakPointer.h>

#include <string>
#include <vector>

vtkStandardNewMacro(vtkSMTornadoSceneHelper);

namespace {

/// What the observer of one Tornado proxy remembers: the Scene File last loaded.
struct Watch {
  vtkWeakPointer<vtkSMProxy> proxy;
  std::string loaded;
};

std::string sceneFileOf(vtkSMProxy *proxy) {
  vtkSMProperty *file = proxy ? proxy->GetProperty("SceneFile") : nullptr;
  const char *name = file ? vtkSMPropertyHelper(file).GetAsString() : nullptr;
  return name ? name : "";
}

/// Pushes the loaded properties and updates the pipeline information (the time steps of the
/// file's frames), so that what is read back right away is the file's.
void pushLoaded(vtkSMProxy *proxy) {
  proxy->UpdateVTKObjects();
  if (vtkSMSourceProxy *source = vtkSMSourceProxy::SafeDownCast(proxy))
    source->UpdatePipelineInformation();
}

/// After every push of the proxy: a Scene File other than the one last loaded is loaded into
/// the properties, which are then pushed (this handler runs again, and finds nothing to do).
void onUpdate(vtkObject *, unsigned long, void *clientData, void *) {
  Watch *watch = static_cast<Watch *>(clientData);
  vtkSMProxy *proxy = watch->proxy;
  if (!proxy)
    return;
  const std::string name = sceneFileOf(proxy);
  if (name == watch->loaded)
    return;
  watch->loaded = name;
  if (vtkSMTornadoSceneHelper::LoadSceneIntoProperties(proxy, 0))
    pushLoaded(proxy);
}

void deleteWatch(void *clientData) { delete static_cast<Watch *>(clientData); }

} // namespace

vtkSMTornadoSceneHelper::vtkSMTornadoSceneHelper() = default;
vtkSMTornadoSceneHelper::~vtkSMTornadoSceneHelper() = default;

bool vtkSMTornadoSceneHelper::LoadSceneIntoProperties(vtkSMProxy *proxy, vtkMTimeType keepAfter) {
  vtkSMProperty *info = proxy ? proxy->GetProperty("SceneFileJson") : nullptr;
  if (!info || sceneFileOf(proxy).empty())
    return false;
  // The VTK object (on the server) reads the file; its scene comes back as a scene document.
  proxy->UpdatePropertyInformation(info);
  const char *json = vtkSMPropertyHelper(info).GetAsString();
  if (!json || !*json)
    return false; // cannot be loaded: the source reports why on every update
  tf::Scene scene;
  try {
    scene = tf::parseScene(json);
  } catch (const tf::Error &) {
    return false;
  }
  // A property set explicitly while the proxy was being created keeps its value.
  const auto settable = [&](const std::string &name) -> vtkSMProperty * {
    vtkSMProperty *p = proxy->GetProperty(name.c_str());
    return p && (keepAfter == 0 || p->GetMTime() <= keepAfter) ? p : nullptr;
  };
  for (const tf::SceneKey &k : tf::sceneKeys()) {
    if (!k.property)
      continue;
    vtkSMProperty *p = settable(k.property);
    if (k.type == tf::KeyType::Points || k.type == tf::KeyType::Keyframes) {
      std::vector<double> flat;
      if (k.type == tf::KeyType::Points) {
        for (const tf::Vec3 &x : scene.core.points)
          flat.insert(flat.end(), {x.x, x.y, x.z});
      } else {
        for (const tf::ProfileKeyframe &f : scene.funnel.keyframes)
          for (const tf::Vec2 &zr : f.profile)
            flat.insert(flat.end(), {f.time, zr.x, zr.y});
      }
      if (p)
        vtkSMPropertyHelper(p).Set(flat.data(), static_cast<unsigned int>(flat.size()));
      continue;
    }
    const tf::KeyValue v = k.get(scene);
    if (p) {
      vtkSMPropertyHelper helper(p);
      switch (k.type) {
      case tf::KeyType::Number: helper.Set(v.number); break;
      case tf::KeyType::Integer:
      case tf::KeyType::Boolean:
      case tf::KeyType::Choice: helper.Set(static_cast<int>(v.integer)); break;
      case tf::KeyType::String: helper.Set(v.text.c_str()); break;
      case tf::KeyType::Vector3: {
        const double x[3] = {v.vector.x, v.vector.y, v.vector.z};
        helper.Set(x, 3);
        break;
      }
      case tf::KeyType::Points:
      case tf::KeyType::Keyframes: break;
      }
    }
    if (k.applies == tf::KeyApplies::Present)
      if (vtkSMProperty *given = settable(std::string(k.property) + "Given"))
        vtkSMPropertyHelper(given).Set(v.present ? 1 : 0);
  }
  // The list form of core.wind is the Core Wind Keyframes table (rows time, x, y, z; no rows:
  // the constant Core Wind).
  if (vtkSMProperty *windKeyframes = settable("CoreWindKeyframes")) {
    std::vector<double> flat;
    for (const tf::WindKeyframe &w : scene.core.windKeyframes)
      flat.insert(flat.end(), {w.time, w.wind.x, w.wind.y, w.wind.z});
    vtkSMPropertyHelper(windKeyframes).Set(flat.data(), static_cast<unsigned int>(flat.size()));
  }
  // The file's keyframes are the profile: the preset goes back to the Keyframes table.
  if (vtkSMProperty *preset = settable("FunnelProfilePreset"))
    vtkSMPropertyHelper(preset).Set(0);
  return true;
}

void vtkSMTornadoSceneHelper::PostInitializeProxy(vtkSMProxy *proxy, vtkPVXMLElement *,
                                                  vtkMTimeType initializationTimeStamp) {
  if (!proxy)
    return;
  // Pushed at once: the controller updates the pipeline information (the time steps) next.
  if (LoadSceneIntoProperties(proxy, initializationTimeStamp))
    proxy->UpdateVTKObjects();
  // Watch the proxy for a Scene File changed later (its lifetime: the proxy's).
  Watch *watch = new Watch{proxy, sceneFileOf(proxy)};
  vtkNew<vtkCallbackCommand> callback;
  callback->SetCallback(onUpdate);
  callback->SetClientData(watch);
  callback->SetClientDataDeleteCallback(deleteWatch);
  proxy->AddObserver(vtkCommand::UpdateEvent, callback);
}

void vtkSMTornadoSceneHelper::PrintSelf(ostream &os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
}
