"""Scene files and the Tornado source's properties, from pvpython or ParaView's Python Shell.

    import sys; sys.path.insert(0, "Data/examples")
    import twisterforge_scene as tfs
    t = Tornado()
    tfs.apply_scene(t, "Data/scenes/hourglass.json")   # the scene's keys -> the properties
    t.CoreCirculation = 30000.0                            # ... edit them in the panel or here
    tfs.save_scene(t, "my_tornado.json")               # the properties -> a scene file
    tfs.preset_to_keyframes(t, "wedge", 900.0, 350.0)  # start the Keyframes table from a preset

apply_scene() clears Scene File and sets every property from a scene file (a missing key takes
the property's default, as in the file format), so the tornado is then edited in the
Properties panel. The scene key <-> property names are read from the Tornado's own properties
(key_properties), which the plug-in generates from the engine's key table; the table is in
Documentation/scene-file.md.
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
    """Sets the Tornado `proxy`'s properties from `scene` (a path or a parsed scene dict) and
    clears its Scene File; a key the scene leaves out takes its property's default, as in the
    file format. A key that the Tornado has no property for raises ValueError naming it (the
    source itself validates the values, with messages naming key and property)."""
    folder = os.getcwd()
    if not isinstance(scene, dict):
        folder = os.path.dirname(os.path.abspath(scene))
        with open(scene) as f:
            scene = json.load(f)
    mapping = key_properties(proxy)
    settings = {}
    for section, values in scene.items():
        if section == "version":
            continue
        members = values.items() if isinstance(values, dict) else [(None, values)]
        if not isinstance(values, dict) and section not in mapping:
            raise ValueError("scene: \"%s\" must be an object" % section)
        for member, value in members:
            key = section if member is None else section + "." + member
            if key not in mapping:
                raise ValueError("scene: unknown key \"%s\" (no property of the Tornado)" % key)
            if key == "core.wind" and isinstance(value, list) and value and isinstance(value[0], dict):
                # The list form: the Core Wind Keyframes table, rows (time, x, y, z).
                settings["CoreWindKeyframes"] = [float(c) for k in value
                                                 for c in [k.get("time", 0.0)] + list(k["wind"])]
                continue
            settings[mapping[key]] = _value(key, value, folder)
            if proxy.GetProperty(mapping[key] + "Given") is not None:
                settings[mapping[key] + "Given"] = 1
    proxy.SceneFile = ""
    if proxy.GetProperty("FunnelProfilePreset") is not None:
        proxy.FunnelProfilePreset = "keyframes"
    names = set(mapping.values())
    names |= {n + "Given" for n in mapping.values() if proxy.GetProperty(n + "Given") is not None}
    if proxy.GetProperty("CoreWindKeyframes") is not None:
        names.add("CoreWindKeyframes")  # no rows unless the scene's core.wind is a list
    for name in sorted(names):
        if name in settings:
            proxy.SetPropertyWithName(name, settings[name])
        else:
            proxy.GetProperty(name).SMProperty.ResetToDefault()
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
