"""Helpers of the driving scripts that use the profile editor of the Funnel group (the
Properties panel's widget of FunnelKeyframes, Plugin/Behaviors/pqTwisterForgeProfileWidget.cxx):
synthesized mouse and key events on its plot and strip at the pixels of profile points, and
what it drew, through the plug-in's C entry points (Plugin/Behaviors/TwisterForgeGuiAutomation.cxx)
called with ctypes, like tfgui.activate.
"""
import ctypes
import shutil
import subprocess

import tfgui
from tfgui import note

PLOT = "TwisterForgeProfilePlot"
STRIP = "TwisterForgeKeyframeStrip"
KEY_DELETE = 0x01000007  # Qt::Key_Delete

_ready = False


def _lib():
    global _ready
    lib = tfgui._gui()
    if not _ready:
        d2 = ctypes.POINTER(ctypes.c_double)
        lib.twisterforge_gui_mouse.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_double,
                                               ctypes.c_double, ctypes.c_int]
        lib.twisterforge_gui_key.argtypes = [ctypes.c_char_p, ctypes.c_int]
        lib.twisterforge_gui_set_value.argtypes = [ctypes.c_char_p, ctypes.c_double]
        lib.twisterforge_gui_show.argtypes = [ctypes.c_char_p]
        lib.twisterforge_gui_resize_dock.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_int]
        lib.twisterforge_gui_resize.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_int]
        lib.twisterforge_gui_wait.argtypes = [ctypes.c_int]
        lib.twisterforge_gui_grab.argtypes = [ctypes.c_char_p, ctypes.c_char_p]
        lib.twisterforge_gui_geometry.argtypes = [ctypes.c_char_p, ctypes.POINTER(ctypes.c_int)]
        lib.twisterforge_gui_profile_pixel.argtypes = [ctypes.c_double, ctypes.c_double, d2]
        lib.twisterforge_gui_profile_strip_pixel.argtypes = [ctypes.c_double, d2]
        lib.twisterforge_gui_profile_curve.argtypes = [ctypes.c_int, d2, ctypes.c_int]
        lib.twisterforge_gui_profile_rows.argtypes = [d2, ctypes.c_int]
        lib.twisterforge_gui_profile_message.argtypes = [ctypes.c_char_p, ctypes.c_int]
        _ready = True
    return lib


def _check(ok, what):
    if not ok:
        raise RuntimeError("GUI: %s failed (no such widget?)" % what)


def pixel(z, r):
    """The plot's pixel (x, y) of the profile point (z, r) (m)."""
    xy = (ctypes.c_double * 2)()
    _check(_lib().twisterforge_gui_profile_pixel(z, r, xy), "profile pixel")
    return xy[0], xy[1]


def strip_pixel(t):
    xy = (ctypes.c_double * 2)()
    _check(_lib().twisterforge_gui_profile_strip_pixel(t, xy), "strip pixel")
    return xy[0], xy[1]


def mouse(widget, action, xy, button=1):
    """action: 0 press, 1 move (button held), 2 release; button 1 left, 2 right."""
    _check(_lib().twisterforge_gui_mouse(widget.encode(), action, xy[0], xy[1], button),
           "mouse on %s" % widget)


def drag(widget, start, end, steps=8):
    """Press at start, move in steps to end, release there (pixels)."""
    mouse(widget, 0, start)
    for k in range(1, steps + 1):
        w = k / float(steps)
        mouse(widget, 1, (start[0] + w * (end[0] - start[0]), start[1] + w * (end[1] - start[1])))
    mouse(widget, 2, end)


def click(widget, xy, button=1):
    mouse(widget, 0, xy, button)
    mouse(widget, 2, xy, button)


def key(widget, code):
    """A key press; True when the widget took the key before the GUI's shortcuts."""
    taken = _lib().twisterforge_gui_key(widget.encode(), code)
    _check(taken, "key on %s" % widget)
    return taken == 2


def set_value(name, value):
    _check(_lib().twisterforge_gui_set_value(name.encode(), float(value)), "value of " + name)


def show(name):
    _check(_lib().twisterforge_gui_show(name.encode()), "show " + name)


def resize_dock(name, width=0, height=0):
    """A dock's width and height (0: as it is)."""
    return bool(_lib().twisterforge_gui_resize_dock(name.encode(), int(width), int(height)))


def wait(ms):
    """Runs the GUI's events (and timers) for ms milliseconds."""
    _lib().twisterforge_gui_wait(int(ms))


def resize(name, width, height):
    """Resizes a widget (name "": the main window)."""
    _check(_lib().twisterforge_gui_resize(name.encode(), int(width), int(height)), "resize")


def grab(name, path):
    """Saves a picture of the widget (name "" : the main window)."""
    _check(_lib().twisterforge_gui_grab(name.encode(), path.encode()), "grab " + (name or "GUI"))
    note("picture %s" % path)


def screenshot(path):
    """A picture of the whole screen the GUI is on (xvfb's), as the user sees it, taken by
    ImageMagick's import (the OpenGL views included); without it, a picture of the main
    window."""
    source = "main window"
    _lib().twisterforge_gui_grab(b"", path.encode())  # also processes the pending events
    if shutil.which("import"):
        subprocess.run(["import", "-window", "root", path], check=True, timeout=60)
        source = "screen"
    note("picture %s (%s)" % (path, source))


def geometry(name):
    """(x, y, width, height) of the widget in the main window, and whether it is shown."""
    xywh = (ctypes.c_int * 4)()
    shown = _lib().twisterforge_gui_geometry(name.encode(), xywh)
    return tuple(xywh), bool(shown)


def curve(which):
    """The (z, r) samples of a curve the editor drew: 0 the picked keyframe, 1 the blend at the
    current time, 2 the ghost."""
    lib = _lib()
    n = lib.twisterforge_gui_profile_curve(which, None, 0)
    _check(n >= 0, "profile curve")
    buffer = (ctypes.c_double * (2 * max(n, 1)))()
    lib.twisterforge_gui_profile_curve(which, buffer, n)
    return [(buffer[2 * i], buffer[2 * i + 1]) for i in range(n)]


def rows():
    """The (time, z, r) rows the editor shows, flattened."""
    lib = _lib()
    n = lib.twisterforge_gui_profile_rows(None, 0)
    _check(n >= 0, "profile rows")
    buffer = (ctypes.c_double * max(n, 1))()
    lib.twisterforge_gui_profile_rows(buffer, n)
    return list(buffer[:n])


def message():
    buffer = ctypes.create_string_buffer(4096)
    _check(_lib().twisterforge_gui_profile_message(buffer, len(buffer)) >= 0, "profile message")
    return buffer.value.decode()


def picked():
    return _lib().twisterforge_gui_profile_picked()
