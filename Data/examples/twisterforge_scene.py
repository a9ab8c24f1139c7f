"""Scene files and the Tornado source's properties, from pvpython or ParaView's Python Shell.

    import sys; sys.path.insert(0, "Data/examples")
    import twisterforge_scene as tfs
    t = Tornado()
    tfs.apply_scene(t, "Data/scenes/hourglass.json")   # the scene's keys -> the properties
    # (the same as t.SceneFile = "Data/scenes/hourglass.json", or OpenDataFile(...) for a new one)
    t.CoreCirculation = 30000.0                            # ... edit them in the panel or here
    tfs.save_scene(t, "my_tornado.json")               # the properties -> a scene file
    tfs.preset_to_keyframes(t, "wedge", 900.0, 350.0)  # start the Keyframes table from a preset

apply_scene() loads a scene file (or a parsed scene) into the properties, as choosing it as the
Scene File does (File > Open on a scene .json or OpenDataFile("scene.json") does it for a new
Tornado): every property takes the file's value (a missing key its default, as in the file
format), and the tornado is then edited in the Properties panel or here. key_properties() gives
the scene key <-> property names, read from the Tornado's own properties, which the plug-in
generates from the engine's key table; the table is in Documentation/scene-file.md.
"""
import json
import os
import re


def key_properties(proxy):
    """Scene key -> property name of the Tornado `proxy`, read from the proxy itself: the help
    of every scene key's property says "Scene key: core.circulation." (the plug-in's XML is
    generated from the engine's key table, Kernels/Scene/SceneKeys.cpp), so this mapping is
    never a copy to keep in step. A key that may be left out (debris.emit_center) also has a
    "...Given" check box, see apply_scene."""
    mapping = {}
    for name in proxy.ListProperties():
        prop = proxy.GetProperty(name)
        doc = prop.SMProperty.GetDocumentation() if prop is not None else None
        text = " ".join(doc.GetDescription().split()) if doc else ""
        found = re.search(r"Scene key: ([a-z_.]+)\.", text)
        if found:
            mapping[found.group(1)] = name
    return mapping


def _value(key, value, folder):
    if key == "core.points":
        return [float(c) for p in value for c in p]
    if key == "funnel.keyframes":
        return [float(c) for k in value for z, r in k["profile"] for c in (k.get("time", 0.0), z, r)]
    if key in ("terrain.file", "solids.file") and value and not os.path.isabs(value):
        return os.path.normpath(os.path.join(folder, value))  # relative to the scene file
    if isinstance(value, bool):
        return int(value)
    return value


def apply_scene(proxy, scene):
    """Loads `scene` (a path, or a parsed scene dict) into the Tornado `proxy`'s properties, as
    choosing it as the Scene File does (File > Open does it for a new Tornado): every property
    takes the file's value, a key the scene leaves out its default, Funnel Profile Preset goes
    back to the Keyframes table. A path stays the Scene File; a dict's relative file paths are
    taken relative to the current folder and the Scene File is left empty. Raises ValueError
    when the scene cannot be loaded (the source's error names the key and the allowed range)."""
    import tempfile
    path, scratch = None, None
    if isinstance(scene, dict):
        scene = json.loads(json.dumps(scene))
        for section, member in (("terrain", "file"), ("solids", "file")):
            value = scene.get(section, {}).get(member) if isinstance(scene.get(section), dict) else None
            if value:
                scene[section][member] = _value(section + "." + member, value, os.getcwd())
        scratch = tempfile.mkdtemp(prefix="twisterforge-")
        path = os.path.join(scratch, "scene.json")
        with open(path, "w") as f:
            json.dump(scene, f)
    else:
        path = os.path.abspath(scene)
    proxy.SceneFile = ""  # so that choosing the same file again loads it again
    proxy.SceneFile = path
    proxy.UpdatePropertyInformation()
    loaded = proxy.GetProperty("SceneFileJson").GetData()
    if scratch:
        proxy.SceneFile = ""
        os.remove(path)
        os.rmdir(scratch)
    if not loaded:
        raise ValueError("scene: %s cannot be loaded (see the Tornado's error)"
                         % ("the scene" if scratch else path))
    return proxy


def save_scene(proxy, path):
    """Writes the scene in effect of `proxy` (Save Scene) to `path`; returns the path."""
    proxy.SaveSceneFile = os.path.abspath(path)
    proxy.InvokeCommand("SaveScene")
    return proxy.SaveSceneFile


def preset_to_keyframes(proxy, preset, height, base_radius, scratch=None):
    """Fills the Keyframes table with the engine's `preset` profile ("cone", "v", "wedge",
    "cylinder", "hourglass", "c_shape", "shtern") of `height` and `base_radius` (m), as one
    keyframe at t = 0, and selects the table (Profile Preset = keyframes) so that its rows can
    be edited. Returns the rows [(time, z, r), ...]."""
    import tempfile
    proxy.FunnelProfilePreset = preset
    proxy.FunnelPresetHeight = height
    proxy.FunnelPresetBaseRadius = base_radius
    folder = scratch or tempfile.mkdtemp(prefix="twisterforge-")
    path = save_scene(proxy, os.path.join(folder, "preset.json"))
    with open(path) as f:
        keyframes = json.load(f)["funnel"]["keyframes"]
    rows = _value("funnel.keyframes", keyframes, "")
    proxy.FunnelProfilePreset = "keyframes"
    proxy.FunnelKeyframes = rows
    return [tuple(rows[i:i + 3]) for i in range(0, len(rows), 3)]
