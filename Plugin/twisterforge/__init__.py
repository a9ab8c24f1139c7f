"""TwisterForge's Python side, embedded in the plug-in: `import twisterforge.look` works in the
GUI's Python shell, pvpython and pvbatch once the plug-in is loaded (LoadPlugin).

  twisterforge.look   the one look of a Tornado's outputs in a render view (apply_look)
"""
