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
Properties panel. The scene key <-> property names are those of Documentation/scene-file.md.
"""
import json
import os

# Scene key -> Tornado property (Documentation/scene-file.md, "In ParaView and pvpython").
KEY_TO_PROPERTY = {
    ("time", "dt"): "TimeStep",
    ("time", "frame_interval"): "TimeFrameInterval",
    ("time", "frames"): "TimeFrames",
    ("core", "points"): "CorePoints",
    ("core", "interpolation"): "CoreInterpolation",
    ("core", "segments"): "CoreSegments",
    ("core", "circulation"): "CoreCirculation",
    ("core", "core_radius_fraction"): "CoreRadiusFraction",
    ("core", "self_advection"): "CoreSelfAdvection",
    ("core", "wind"): "CoreWind",
    ("core", "top"): "CoreTop",
    ("funnel", "alpha"): "FunnelAlpha",
    ("funnel", "swirl"): "FunnelSwirl",
    ("funnel", "keyframes"): "FunnelKeyframes",
    ("particles", "per_step"): "ParticlesPerStep",
    ("particles", "max"): "ParticlesMax",
    ("particles", "lifetime"): "ParticlesLifetime",
    ("particles", "seed"): "ParticlesSeed",
    ("particles", "emit"): "ParticlesEmit",
    ("particles", "emit_radius_factor"): "ParticlesEmitRadiusFactor",
    ("particles", "device"): "ParticlesDevice",
    ("terrain", "point"): "TerrainPoint",
    ("terrain", "normal"): "TerrainNormal",
}
FREE_TEXT = ("version", "name", "description")


def _flatten(key, value):
    if key == ("core", "points"):
        return [float(c) for p in value for c in p]
    if key == ("funnel", "keyframes"):
        return [float(c) for k in value for z, r in k["profile"] for c in (k["time"], z, r)]
    if isinstance(value, bool):
        return int(value)
    return value


def apply_scene(proxy, scene):
    """Sets the Tornado `proxy`'s properties from `scene` (a path or a parsed scene dict) and
    clears its Scene File. Keys without a property raise ValueError naming the key (the
    source itself validates the values, with messages naming key and property)."""
    if not isinstance(scene, dict):
        with open(scene) as f:
            scene = json.load(f)
    settings = {}
    for section, values in scene.items():
        if section in FREE_TEXT:
            continue
        if not isinstance(values, dict):
            raise ValueError("scene: \"%s\" must be an object" % section)
        for member, value in values.items():
            if section == "terrain" and member == "type":
                if value != "plane":
                    raise ValueError("scene: terrain.type = %r has no properties here; "
                                     "use Scene File for it" % value)
                continue
            if section == "core" and member == "closed":
                if value:
                    raise ValueError("scene: core.closed = true (a ring) has no property")
                continue
            if (section, member) not in KEY_TO_PROPERTY:
                raise ValueError("scene: unknown key \"%s.%s\"" % (section, member))
            settings[KEY_TO_PROPERTY[(section, member)]] = _flatten((section, member), value)
    proxy.SceneFile = ""
    if proxy.GetProperty("FunnelProfilePreset") is not None:
        proxy.FunnelProfilePreset = "keyframes"
    for name in set(KEY_TO_PROPERTY.values()):
        prop = proxy.GetProperty(name)
        if name in settings:
            proxy.SetPropertyWithName(name, settings[name])
        elif prop is not None:
            prop.SMProperty.ResetToDefault()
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
    rows = _flatten(("funnel", "keyframes"), keyframes)
    proxy.FunnelProfilePreset = "keyframes"
    proxy.FunnelKeyframes = rows
    return [tuple(rows[i:i + 3]) for i in range(0, len(rows), 3)]
