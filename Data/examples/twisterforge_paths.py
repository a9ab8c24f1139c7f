"""Where the examples find the plug-in and the scenes: $TWISTERFORGE_PLUGIN, else the default
build folder of the source tree these examples are in."""
import os

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SCENES = os.path.join(ROOT, "Data", "scenes")


def plugin():
    return os.environ.get("TWISTERFORGE_PLUGIN", os.path.join(
        ROOT, "build", "lib", "paraview-plugins", "TwisterForge", "TwisterForge.so"))
