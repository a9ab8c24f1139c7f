"""Run inside the ParaView GUI started as the README says (scripts/paraview.sh --script=THIS,
by RunGui.py): Sources > TwisterForge > Tornado, and the Properties panel's labels read back
(the label beside each property's widget, the header of the Core Points group):
  - a property with a unit shows it after its words: Core Circulation (m²/s), Time Step (s),
    Core Wind (m/s), Particle Time Budget (s), and the Core Points group Core Points (m);
  - a count keeps its words alone: Particles Per Step, Time Frames;
  - the unit is each key's unit in the key table (twisterforge-keys json), for every scene key
    with a unit that has a label in the panel;
  - pvpython's names are the XML labels' words, unchanged: the Tornado has CoreCirculation,
    ParticlesPerStep, CorePoints and no attribute made from a unit.
Writes each finding and PASS (every check held) to the log; quits with os._exit (0 then).
"""
import json
import os
import subprocess
import traceback

from tfgui import note, loaded_plugin, activate, panel_label, panel_rows

status = 1
failures = []


def expect(condition, text):
    note(("ok: " if condition else "FAIL: ") + text)
    if not condition:
        failures.append(text)


try:
    from paraview import simple
    if loaded_plugin():
        note("plug-in loaded")
    before = set(simple.GetSources().values())
    activate("Tornado")  # Sources > TwisterForge > Tornado: its panel is shown
    tornado = [s for s in simple.GetSources().values() if s not in before][0]
    note("the panel's rows:\n" + panel_rows())
    for name, label in (("CoreCirculation", "Core Circulation (m²/s)"),
                        ("TwisterForgeCoreSpline", "Core Points (m)"),
                        ("ParticlesPerStep", "Particles Per Step"),
                        ("TimeFrames", "Time Frames"),
                        ("TimeStep", "Time Step (s)"),
                        ("CoreWind", "Core Wind (m/s)"),
                        ("ParticleTimeBudget", "Particle Time Budget (s)")):
        shown = panel_label(name)
        expect(shown == label, "%s: the panel shows %r (expected %r)" % (name, shown, label))
    # Every key with a unit and a property of its own: the unit from the key table.
    keys = json.loads(subprocess.check_output(
        [os.path.join(os.environ["TF_BUILD"], "bin", "twisterforge-keys"), "json"]))
    keys = keys["keys"] if isinstance(keys, dict) else keys
    checked = 0
    for k in keys:
        # (A check box carries its label itself: no unit, no label beside it.)
        if not k.get("property") or k["type"] in ("points", "keyframes", "boolean"):
            continue
        shown = panel_label(k["property"])
        want = k["label"] + (" (%s)" % k["unit"] if k["unit"] else "")
        if shown != want:
            expect(False, "%s: the panel shows %r (expected %r)" % (k["property"], shown, want))
        checked += 1
    expect(checked > 40, "%d scene-key labels read from the panel" % checked)
    names = tornado.ListProperties()
    expect(all(n in names for n in ("CoreCirculation", "ParticlesPerStep", "CorePoints",
                                    "TimeStep", "ParticleTimeBudget")),
           "pvpython names unchanged")
    expect(not [n for n in names if "m2s" in n or n.endswith("s2") or "m3" in n],
           "no pvpython name made from a unit")
    if failures:
        note("FAIL: %d check(s)" % len(failures))
    else:
        status = 0
        note("PASS")
except Exception:
    note("FAILED:\n" + traceback.format_exc())
os._exit(status)
