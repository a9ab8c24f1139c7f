"""Shared helpers of TwisterForge's pvpython tests.

Where things are comes from the environment (Testing/Python/CMakeLists.txt sets it), with
fallbacks for a run by hand from the source tree with the default build folder:
  TWISTERFORGE_PLUGIN, TWISTERFORGE_CLI, TWISTERFORGE_SOURCE_DIR, TWISTERFORGE_OUTPUT_DIR.

Errors of a VTK algorithm are captured with an ErrorEvent observer on the source's
client-side object (see ErrorCapture): vtkErrorMacro invokes ErrorEvent with the message as
call data and, when an observer is present, does not print it. This is what works in
ParaView 5.11's builtin session (LoadPlugin(..., remote=False)).
"""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.environ.get("TWISTERFORGE_SOURCE_DIR", os.path.normpath(os.path.join(HERE, "..", "..")))
BUILD_DIR = os.path.join(SOURCE_DIR, "build")
PLUGIN = os.environ.get(
    "TWISTERFORGE_PLUGIN",
    os.path.join(BUILD_DIR, "lib", "paraview-plugins", "TwisterForge", "TwisterForge.so"))
CLI = os.environ.get("TWISTERFORGE_CLI", os.path.join(BUILD_DIR, "bin", "twisterforge"))
OUTPUT_DIR = os.environ.get("TWISTERFORGE_OUTPUT_DIR",
                            os.path.join(os.getcwd(), "twisterforge-test-output"))
DEFAULT_SCENE = os.path.join(SOURCE_DIR, "Data", "scenes", "default.json")
BAD_SCENES = os.path.join(SOURCE_DIR, "Testing", "Data", "scenes")

# theory.md §6: the Core's point arrays and their number of components.
CORE_POINT_ARRAYS = {"Velocity": 3, "Curvature": 1, "Tangent": 3, "Normal": 3, "Binormal": 3,
                     "ArcLength": 1}
CORE_FIELD_ARRAYS = ("Circulation", "CoreRadius", "Time")

_failures = []


def check(condition, message):
    """Records a failed check (the test goes on, to report every failure at once)."""
    if not condition:
        _failures.append(message)
        print("FAIL: " + message, flush=True)
    return bool(condition)


def close(a, b, tol):
    return abs(a - b) <= tol


def finish():
    """Exits 1 when any check failed, 0 otherwise."""
    if _failures:
        print("%d check(s) failed" % len(_failures), flush=True)
        sys.exit(1)
    print("all checks passed", flush=True)
    sys.exit(0)


def load_scene(path):
    with open(path) as f:
        return json.load(f)


def load_plugin(namespace):
    """Loads the plug-in into the builtin session and its proxies into `namespace`."""
    from paraview.simple import LoadPlugin
    if not os.path.isfile(PLUGIN):
        print("FAIL: plug-in not found: " + PLUGIN)
        sys.exit(1)
    LoadPlugin(PLUGIN, remote=False, ns=namespace)


class ErrorCapture:
    """Collects the messages of vtkErrorMacro (and warnings) of one algorithm."""

    def __init__(self, proxy):
        from vtkmodules.vtkCommonCore import vtkCommand, VTK_STRING
        from vtkmodules.util.misc import calldata_type
        self.errors = []
        self.warnings = []

        @calldata_type(VTK_STRING)
        def on_error(obj, event, message):
            self.errors.append(message)

        @calldata_type(VTK_STRING)
        def on_warning(obj, event, message):
            self.warnings.append(message)

        # Keep the callables alive as long as the observers.
        self._callbacks = (on_error, on_warning)
        algorithm = proxy.GetClientSideObject()
        algorithm.AddObserver(vtkCommand.ErrorEvent, on_error)
        algorithm.AddObserver(vtkCommand.WarningEvent, on_warning)

    def clear(self):
        del self.errors[:]
        del self.warnings[:]

    def text(self):
        return "\n".join(self.errors)


def derived_scene(name, changes):
    """Writes a copy of the default scene with `changes` ({"particles.per_step": 0, ...})
    into OUTPUT_DIR and returns its path. Used where a test needs the default scene's core
    at late times without paying for the particles, which do not act back on the core.
    A test that sets "particles.per_step" counts on one kind: unless `changes` names
    "particles.condensation_per_step" too, the condensation is off."""
    scene = load_scene(DEFAULT_SCENE)
    if "particles.per_step" in changes and "particles.condensation_per_step" not in changes:
        changes = dict(changes, **{"particles.condensation_per_step": 0})
    for key, value in changes.items():
        section, member = key.split(".")
        scene.setdefault(section, {})[member] = value
    os.makedirs(OUTPUT_DIR, exist_ok=True)
    path = os.path.join(OUTPUT_DIR, name)
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    return path


def core_block(data):
    """The Core polydata in `data`: itself, or the leaf of a composite data set (a .pvd with
    several parts) that carries the Core's arrays; None if there is none."""
    if data is None:
        return None
    if data.IsA("vtkPolyData"):
        return data
    if data.IsA("vtkCompositeDataSet"):
        iterator = data.NewIterator()
        iterator.InitTraversal()
        while not iterator.IsDoneWithTraversal():
            leaf = iterator.GetCurrentDataObject()
            if leaf is not None and leaf.IsA("vtkPolyData") and \
                    all(leaf.GetPointData().GetArray(n) is not None for n in ("Curvature", "ArcLength")):
                return leaf
            iterator.GoToNextItem()
    return None


def fetch(proxy, time):
    """Updates `proxy` at `time` and returns a copy of its output."""
    from paraview import servermanager
    proxy.UpdatePipeline(time)
    return servermanager.Fetch(proxy)


def read_png(path):
    """The RGB pixels of a PNG as floats in [0, 1], shape (rows, columns, 3), row 0 the bottom."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    nx, ny, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).astype(float) / 255.0
    return pixels[:, :3].reshape(ny, nx, 3)


def points_of(polydata):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    if polydata.GetPoints() is None:
        import numpy
        return numpy.zeros((0, 3))
    return vtk_to_numpy(polydata.GetPoints().GetData()).astype(float).copy()


def array_of(attributes, name):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    array = attributes.GetArray(name)
    return None if array is None else vtk_to_numpy(array).astype(float).copy()


def field_value(polydata, name):
    array = polydata.GetFieldData().GetArray(name)
    if array is None or array.GetNumberOfTuples() < 1:
        return None
    return array.GetValue(0)


def polyline_length(points):
    return float(sum(math.dist(points[i], points[i + 1]) for i in range(len(points) - 1)))
