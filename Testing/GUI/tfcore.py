"""Helpers of the driving scripts that use the Core Points group's widget (ParaView's spline
widget drawing the engine's curve, Plugin/Behaviors/pqTwisterForgeCoreSplineWidget.cxx) and the
render view: what it drew, the view's pixels of world points and handles moved as a drag moves
them, through the plug-in's C entry points (Plugin/Behaviors/TwisterForgeGuiAutomation.cxx)
called with ctypes, like tfgui.activate.
"""
import ctypes

import tfgui

_ready = False


def _lib():
    global _ready
    lib = tfgui._gui()
    if not _ready:
        d = ctypes.POINTER(ctypes.c_double)
        lib.twisterforge_gui_core_curve.argtypes = [d, ctypes.c_int]
        lib.twisterforge_gui_core_points.argtypes = [d, ctypes.c_int]
        lib.twisterforge_gui_core_message.argtypes = [ctypes.c_char_p, ctypes.c_int]
        lib.twisterforge_gui_view_pixel.argtypes = [ctypes.c_double, ctypes.c_double,
                                                    ctypes.c_double, d]
        lib.twisterforge_gui_core_move_handle.argtypes = [ctypes.c_int, ctypes.c_double,
                                                          ctypes.c_double, ctypes.c_double,
                                                          ctypes.c_int]
        _ready = True
    return lib


def _points(function):
    n = function(None, 0)
    if n < 0:
        raise RuntimeError("GUI: no Core Points widget")
    buffer = (ctypes.c_double * (3 * max(n, 1)))()
    function(buffer, n)
    return [tuple(buffer[3 * i:3 * i + 3]) for i in range(n)]


def curve():
    """The engine's curve the widget drew, [(x, y, z), ...] (empty: no core)."""
    return _points(_lib().twisterforge_gui_core_curve)


def control_points():
    """The control points the widget made it of (CorePoints as the panel holds them)."""
    return _points(_lib().twisterforge_gui_core_points)


def shown():
    """Whether the curve is in the render view and shown."""
    return _lib().twisterforge_gui_core_shown() == 1


def message():
    buffer = ctypes.create_string_buffer(4096)
    if _lib().twisterforge_gui_core_message(buffer, len(buffer)) < 0:
        raise RuntimeError("GUI: no Core Points widget")
    return buffer.value.decode()


def pixel(point):
    """((x, y) in the active render view's widget, (x, y) on the screen) of a world point."""
    xy = (ctypes.c_double * 4)()
    if not _lib().twisterforge_gui_view_pixel(point[0], point[1], point[2], xy):
        raise RuntimeError("GUI: no active render view")
    return (xy[0], xy[1]), (xy[2], xy[3])


def move_handle(index, point, phase):
    """Handle `index` moved as a drag does: phase 0 the drag's start, 1 a step to point, 2 its
    end (the widget's representation moved, then its interaction events)."""
    if not _lib().twisterforge_gui_core_move_handle(index, point[0], point[1], point[2], phase):
        raise RuntimeError("GUI: no handle %d to move" % index)
