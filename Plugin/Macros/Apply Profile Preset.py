"""TwisterForge macro "Apply Profile Preset" (ParaView GUI: Macros menu / toolbar).

Fills the active Tornado's Keyframes table with the profile of the Profile Preset picked in its
Properties panel (with its Preset Height and Preset Base Radius; picked values count even before
Apply), then sets Profile Preset back to "keyframes" so that the table's rows are in effect and
can be edited. The rows are the ones the engine itself uses for that preset (one keyframe at
t = 0, as written by Save Scene), so the tornado looks the same before and after.

ParaView 5.11 lists the macros of its user Macros folder and of the folders in PV_MACRO_PATH
(a plug-in cannot add one): start the GUI with PV_MACRO_PATH=<checkout>/Plugin/Macros, or
use Macros > Import new macro... once (Documentation/user-guide.md, "Funnel profiles").
"""
import json
import os
import tempfile

from paraview import simple


def _tornado():
    active = simple.GetActiveSource()
    if active is not None and active.GetXMLName() == "Tornado":
        return active
    tornadoes = [s for s in simple.GetSources().values() if s.GetXMLName() == "Tornado"]
    if len(tornadoes) == 1:
        return tornadoes[0]
    raise RuntimeError("Apply Profile Preset: select a Tornado in the Pipeline Browser first")


def _picked(proxy, name):
    """The value shown in the Properties panel: the unchecked value, applied or not."""
    return proxy.GetProperty(name).SMProperty.GetUncheckedElement(0)


def apply_profile_preset(proxy):
    preset = int(_picked(proxy, "FunnelProfilePreset"))
    if preset == 0:
        raise RuntimeError("Apply Profile Preset: pick a Profile Preset other than keyframes "
                           "first (cone, v, wedge, cylinder, hourglass, c_shape, shtern)")
    height = float(_picked(proxy, "FunnelPresetHeight"))
    radius = float(_picked(proxy, "FunnelPresetBaseRadius"))
    proxy.GetProperty("FunnelProfilePreset").SMProperty.SetElement(0, preset)
    proxy.GetProperty("FunnelPresetHeight").SMProperty.SetElement(0, height)
    proxy.GetProperty("FunnelPresetBaseRadius").SMProperty.SetElement(0, radius)
    previous = proxy.SaveSceneFile
    folder = tempfile.mkdtemp(prefix="twisterforge-preset-")
    path = os.path.join(folder, "preset.json")
    try:
        proxy.SaveSceneFile = path
        proxy.UpdateVTKObjects()
        proxy.InvokeCommand("SaveScene")
        with open(path) as f:
            keyframes = json.load(f)["funnel"]["keyframes"]
    finally:
        proxy.SaveSceneFile = previous
        if os.path.exists(path):
            os.remove(path)
        os.rmdir(folder)
    rows = [float(c) for k in keyframes for z, r in k["profile"] for c in (k["time"], z, r)]
    proxy.GetProperty("FunnelProfilePreset").SMProperty.SetElement(0, 0)
    proxy.FunnelKeyframes = rows
    proxy.UpdateVTKObjects()
    return rows


rows = apply_profile_preset(_tornado())
print("Apply Profile Preset: %d Keyframes rows" % (len(rows) // 3))
simple.Render()
