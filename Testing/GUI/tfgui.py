"""Helpers of the driving scripts that run inside the ParaView GUI (paraview --script=...,
started by guirun.py through scripts/paraview.sh, as the README starts it).

The GUI's Python has no Qt bindings: clicks go through the plug-in's two C entry points
(Plugin/Behaviors/TwisterForgeGuiAutomation.cxx), called with ctypes on the plug-in library
ParaView loaded, which find a QAction or a button by its object name and trigger or click it.
"""
import ctypes
import os

from paraview import servermanager

LOG = open(os.environ["TWISTERFORGE_GUI_LOG"], "w")


def note(text):
    LOG.write(text + "\n")
    LOG.flush()


def loaded_plugin():
    """(file name, auto load) of the TwisterForge plug-in as Tools > Manage Plugins lists it
    (the plug-in manager's local information), or None when it is not loaded."""
    manager = servermanager.vtkSMProxyManager.GetProxyManager().GetPluginManager()
    info = manager.GetLocalInformation()
    for i in range(info.GetNumberOfPlugins()):
        if info.GetPluginName(i) == "TwisterForge" and info.GetPluginLoaded(i):
            return info.GetPluginFileName(i), bool(info.GetAutoLoad(i))
    return None


_lib = None


def _gui():
    global _lib
    if _lib is None:
        plugin = loaded_plugin()
        if plugin is None:
            raise RuntimeError("the TwisterForge plug-in is not loaded")
        # PyDLL: the call keeps the GIL (CDLL would release it), as a click from the Python
        # shell does; what the click runs may run Python (Apply runs twisterforge.look).
        _lib = ctypes.PyDLL(plugin[0])
        _lib.twisterforge_gui_activate.argtypes = [ctypes.c_char_p]
        _lib.twisterforge_gui_describe.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int]
        _lib.twisterforge_gui_wait.argtypes = [ctypes.c_int]
        _lib.twisterforge_gui_label.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int]
        _lib.twisterforge_gui_set_text.argtypes = [ctypes.c_char_p, ctypes.c_char_p]
    return _lib


def activate(object_name):
    """Triggers the QAction (or clicks the button) of that object name, as a click does."""
    if not _gui().twisterforge_gui_activate(object_name.encode()):
        raise RuntimeError("no enabled action or button named %r in the GUI" % object_name)
    note("activated %s" % object_name)


def describe(object_name):
    """(text, [object names of the toolbars / menus showing it]) of a QAction, or None."""
    buffer = ctypes.create_string_buffer(1024)
    if _gui().twisterforge_gui_describe(object_name.encode(), buffer, len(buffer)) < 0:
        return None
    text, where = buffer.value.decode().split("|", 1)
    return text, [w for w in where.split(",") if w]


def new_tornado_applied():
    """Sources > TwisterForge > Tornado, then Apply, as a user does: returns the Tornado."""
    from paraview import simple
    before = set(simple.GetSources().values())
    activate("Tornado")  # the Sources menu's entry (its object name is the proxy's name)
    created = [s for s in simple.GetSources().values() if s not in before]
    if len(created) != 1 or created[0].GetXMLName() != "Tornado":
        raise RuntimeError("Sources > TwisterForge > Tornado made %s" % created)
    activate("Accept")  # the Properties panel's Apply button
    return created[0]


def representation(source, port, view):
    """The representation of the source's output port in the view, or None."""
    proxy = view.SMProxy.FindRepresentation(source.SMProxy, port)
    return servermanager._getPyProxy(proxy) if proxy else None


def wait(milliseconds):
    """Lets the GUI run (its event loop: timers fire, views render) for that long, as a user
    who does nothing; the driving script blocks it otherwise."""
    _gui().twisterforge_gui_wait(int(milliseconds))


def panel_label(object_name):
    """The text of the label the shown Properties panel gives the widget of that object name
    (a property's name; a group's widget: its header), or None."""
    buffer = ctypes.create_string_buffer(1024)
    if _gui().twisterforge_gui_label(object_name.encode(), buffer, len(buffer)) < 0:
        return None
    return buffer.value.decode()


def type_into(object_name, text):
    """Types text into the line edit of the panel's widget of that object name and presses
    Enter, as a user's edit does."""
    if not _gui().twisterforge_gui_set_text(object_name.encode(), str(text).encode()):
        raise RuntimeError("no enabled line edit in the panel's %r" % object_name)
    note("typed %s into %s" % (text, object_name))


def panel_rows():
    """The shown Properties panel's grid, one "row column span name class text" a widget."""
    buffer = ctypes.create_string_buffer(65536)
    _gui().twisterforge_gui_panel_rows.argtypes = [ctypes.c_char_p, ctypes.c_int]
    _gui().twisterforge_gui_panel_rows(buffer, len(buffer))
    return buffer.value.decode()
