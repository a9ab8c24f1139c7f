"""The museum kiosk (scripts/museum.sh), under xvfb: it starts, plays at a steady pace, loops over
its playlist, shows the captions of the scene, and recovers after its player is killed.

Runs scripts/museum.sh on Testing/Data/museum/playlist.txt (two short scenes: 4 and 3 frames,
0.5 s apart) in a 200x150 window, with --log: one line per presented frame (a JSON object:
the pid, the pass over the playlist, the entry, frame k, its scene time t, its due and
presentation times `shown` in seconds after the scene's first frame, the caption shown).
Waits until the playlist wrapped, kills the player with SIGKILL, waits until the supervisor started a new one and it shows
frames again, then stops the kiosk with `scripts/museum.sh --stop`.

The pace is checked on the log. Deterministic: every frame's due time is exactly its scene
time (t_k = k x frame interval of the scene file, real time), no frame is presented before its
due time, the frames of a scene are presented in strictly increasing order (none twice, none
out of order), and a scene that was not cut off ends with its last frame. On wall time, with a
generous bound (a noisy, shared machine): the median interval between presented frames is
within +-50 % of the frame interval (0.25 s to 0.75 s for 0.5 s).
Keys and the mouse (xdotool, where installed) neither stop the player nor move its camera
(the log has the camera's position at every frame). Also: the pure functions (the playlist's parser on the shipped and on bad playlists, the
choice of the next frame, the caption at a time) against known answers, and the cache (a
second prepare computes nothing).

With the argument `watchdog`: a hung player (SIGSTOP) is killed by the supervisor's watchdog
and replaced, and playback resumes.
"""
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tftest  # noqa: E402
from tftest import check  # noqa: E402

ROOT = tftest.SOURCE_DIR
SCRIPTS = os.path.join(ROOT, "scripts")
sys.path.insert(0, SCRIPTS)
import museum_kiosk as kiosk  # noqa: E402

DATA = os.path.join(ROOT, "Testing", "Data", "museum")
PLAYLIST = os.path.join(DATA, "playlist.txt")
OUT = tftest.OUTPUT_DIR
CACHE = os.path.join(OUT, "cache")
LOG = os.path.join(OUT, "kiosk.log")
PVPYTHON = os.environ.get("PVPYTHON", "/usr/bin/pvpython")
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
INTERVAL = 0.5  # the test scenes' time.frame_interval (checked below)


def parse_log():
    """[(event, {key: value})] of the kiosk's log (a JSON object a line)."""
    rows = []
    if not os.path.isfile(LOG):
        return rows
    with open(LOG) as f:
        for line in f:
            if not line.endswith("\n"):
                break  # a line being written
            row = json.loads(line)
            rows.append((row["event"], row))
    return rows


def frames(rows):
    return [f for kind, f in rows if kind == "frame"]


def wait_for(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition(frames(parse_log()))
        if value:
            return value
        time.sleep(0.1)
    check(False, "timed out after %d s waiting for %s" % (timeout, what))
    return None


def alive(pid):
    try:
        os.kill(pid, 0)
    except OSError:
        return False
    return True


def poke_window():
    """Types and clicks at the kiosk's window with xdotool (skipped, and said so, without
    it). True when done."""
    if not shutil.which("xdotool"):
        print("xdotool not found: the keys-and-mouse check is skipped")
        return False
    r = subprocess.run(["xdotool", "search", "--name", "TwisterForge"], capture_output=True,
                       text=True)
    windows = r.stdout.split()
    if not check(windows, "xdotool finds the kiosk's window (%s)" % r.stderr.strip()):
        return False
    w = windows[0]
    commands = [["mousemove", "--window", w, "50", "50", "mousedown", "1", "mousemove",
                 "--window", w, "150", "100", "mouseup", "1"],
                ["click", "--window", w, "3"], ["click", "--window", w, "4"]]
    commands += [["key", "--window", w, k] for k in ("q", "e", "r", "3", "f", "Escape",
                                                     "ctrl+q", "alt+F4")]
    for c in commands:
        subprocess.run(["xdotool"] + c, capture_output=True)
    return True


def hold_display():
    """A second X client for the whole test (`xprop -root -spy`, or None without xprop): an X
    server resets when its last client leaves, and a player started during the reset of xvfb's
    server fails to connect ("bad X server connection"; the supervisor then retries after its
    back-off). A museum's X session always has other clients; this keeps the test's server
    alike."""
    if not shutil.which("xprop"):
        return None
    return subprocess.Popen(["xprop", "-root", "-spy"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)


def release_display(holder):
    if holder is not None:
        holder.terminate()
        holder.wait()


def test_pure_functions():
    # The shipped playlist: the four scenes, life_cycle's captions one per profile keyframe
    # (its five stages), in increasing time.
    entries = kiosk.parse_playlist(os.path.join(ROOT, "Data", "museum", "playlist.txt"))
    names = [os.path.basename(e["scene"]) for e in entries]
    check(names == ["life_cycle.json", "wedge.json", "waterspout_static.json",
                    "house_wedge.json"], "the shipped playlist's scenes: %s" % names)
    life = tftest.load_scene(entries[0]["scene"])
    stages = [c[0] for c in entries[0]["captions"]]
    check(len(stages) == len(life["funnel"]["keyframes"]) == 5,
          "life_cycle: a caption per stage (keyframe), got %d" % len(stages))
    check(stages == sorted(stages) and stages[0] == 0.0, "life_cycle's captions start at 0, "
          "in order: %s" % stages)
    check(all(c[1] for e in entries for c in e["captions"]), "every caption has a text")
    # A caption's continuation line.
    joined = entries[3]["captions"][0][1]
    check("foundation" in joined and "\n" not in joined,
          "house_wedge: the continued caption is one text: %r" % joined)

    # Bad playlists exit 1 with a message naming the line.
    bad = {"caption_first": "    0  a caption before any scene\n",
           "bad_time": "wedge\n    soon  a caption\n",
           "negative_time": "wedge\n    -1  a caption\n",
           "times_down": "wedge\n    2  b\n    1  a\n",
           "no_scene_file": "no_such_scene\n",
           "empty": "# nothing\n"}
    os.makedirs(OUT, exist_ok=True)
    for name, text in bad.items():
        path = os.path.join(OUT, "bad_%s.txt" % name)
        with open(path, "w") as f:
            f.write(text)
        r = subprocess.run([PYTHON, os.path.join(SCRIPTS, "museum_kiosk.py"),
                            "prepare", "--playlist", path, "--cache",
                            os.path.join(OUT, "bad_cache"), "--cli", tftest.CLI],
                           capture_output=True, text=True)
        check(r.returncode == 1 and "museum: error:" in r.stderr,
              "bad playlist %s: exit 1 with an error (got %d: %s)"
              % (name, r.returncode, r.stderr.strip()[-200:]))
        if name not in ("empty",):
            check(("%s:" % path) in r.stderr, "bad playlist %s: the error names the file and "
                  "line: %s" % (name, r.stderr.strip()[-200:]))

    # The one look's ground: the sea for a waterspout (by its file name or its name).
    grounds = [kiosk.ground_of(e["scene"], tftest.load_scene(e["scene"])) for e in entries]
    check(grounds == ["land", "land", "sea", "land"], "the grounds: %s" % grounds)
    check(kiosk.ground_of("/x/spout.json", {"name": "A Waterspout"}) == "sea",
          "ground_of: a waterspout by its name")

    # The next frame: frames due at 0, 0.2, 0.4, 0.6.
    due = kiosk.schedule([1.0, 1.2, 1.4, 1.6], 1.0)
    check(all(tftest.close(a, b, 1e-12) for a, b in zip(due, [0.0, 0.2, 0.4, 0.6])),
          "schedule: due times t_k - t_0: %s" % due)
    check(kiosk.schedule([0.0, 0.5], 2.0) == [0.0, 0.25], "schedule at speed 2")
    check(kiosk.next_frame(0, due, 0.05) == 1, "next_frame: on time, the next one")
    check(kiosk.next_frame(0, due, 0.45) == 2, "next_frame: frame 2 is due: frame 1 is skipped")
    check(kiosk.next_frame(0, due, 9.0) == 3, "next_frame: late: the last frame, never beyond")
    check(kiosk.next_frame(3, due, 9.0) == 4, "next_frame: after the last: the end (4)")
    # The caption at a time: the last one whose time is <= t.
    caps = [[0.0, "a"], [0.6, "b"], [2.0, "c"]]
    got = [kiosk.caption_index(caps, t) for t in (0.0, 0.59, 0.6, 1.9, 2.0, 50.0)]
    check(got == [0, 0, 1, 1, 2, 2], "caption_index: %s" % got)


def test_kiosk():
    scenes = {name: tftest.load_scene(os.path.join(DATA, name + ".json"))
              for name in ("kiosk_a", "kiosk_b")}
    for name, s in scenes.items():
        check(tftest.close(s["time"]["frame_interval"], INTERVAL, 1e-12),
              "%s: frame interval %g s" % (name, INTERVAL))
    shutil.rmtree(CACHE, ignore_errors=True)
    if os.path.exists(LOG):
        os.remove(LOG)
    env = dict(os.environ, TWISTERFORGE_CLI=tftest.CLI, PVPYTHON=PVPYTHON)
    started = time.monotonic()
    holder = hold_display()
    kiosk_log = open(os.path.join(OUT, "museum.out"), "w")
    proc = subprocess.Popen(
        ["bash", os.path.join(SCRIPTS, "museum.sh"), "--playlist", PLAYLIST, "--cache", CACHE,
         "--log", LOG, "--size", "200x150", "--hold", "0"],
        env=env, stdout=kiosk_log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        run_kiosk(proc, env, scenes)
    finally:
        if proc.poll() is None:  # a failed check left it running: end it and its player
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        kiosk_log.close()
        release_display(holder)
        print("kiosk test: %.1f s; its output:" % (time.monotonic() - started))
        with open(os.path.join(OUT, "museum.out")) as f:
            print(f.read()[-3000:])


def run_kiosk(proc, env, scenes):
    # 1. It starts, plays, and the playlist wraps: a frame of the second pass.
    looped = wait_for(lambda fr: [f for f in fr if f["pass"] >= 1], 60, "the playlist to wrap")
    if not looped:
        return
    first_pid = looped[0]["pid"]
    # Keys and the mouse do nothing: VTK's exit keys (q, e), Escape, Alt+F4, a drag, the wheel.
    poked = poke_window()
    if poked:
        shown = len(frames(parse_log()))
        wait_for(lambda fr: len(fr) >= shown + 2, 60, "two frames after the keys and the mouse")
    # 2. Kill the player (its ParaView) with SIGKILL, in the middle of a scene.
    victim = frames(parse_log())[-1]
    check(victim["pid"] == first_pid and alive(first_pid), "the player runs (pid %d)" % first_pid)
    os.kill(first_pid, signal.SIGKILL)
    # What the player had begun when it died (kiosk-state.json: written as a scene begins,
    # before its first frame): the scene of its last frame, or the next one when the kill
    # came between the two.
    with open(os.path.join(CACHE, "kiosk-state.json")) as f:
        state = json.load(f)["entry"]
    check(state in (victim["entry"], (victim["entry"] + 1) % 2),
          "the state at the kill names the scene playing or the next (%d after %d)"
          % (state, victim["entry"]))
    # 3. The supervisor starts another player, which plays again.
    resumed = wait_for(lambda fr: [f for f in fr if f["pid"] != first_pid][1:], 60,
                       "a restarted player to show 2 frames")
    if not resumed:
        return
    second_pid = resumed[0]["pid"]
    # 4. Stop: the supervisor ends, and its player with it.
    r = subprocess.run(["bash", os.path.join(SCRIPTS, "museum.sh"), "--stop", "--cache", CACHE],
                       env=env, capture_output=True, text=True, timeout=30)
    check(r.returncode == 0 and "stopped" in r.stdout, "museum.sh --stop: %d %s %s"
          % (r.returncode, r.stdout, r.stderr))
    try:
        rc = proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        rc = None
    check(rc == 0, "the supervisor exits 0 when stopped (got %s)" % rc)
    time.sleep(0.5)
    check(not alive(second_pid), "the player (pid %d) ended with the kiosk" % second_pid)
    check(not os.path.exists(os.path.join(CACHE, "museum.pid")), "the pid file is removed")

    rows = parse_log()
    fr = frames(rows)
    supervisor = [f["text"] for kind, f in rows if kind == "supervisor"]
    exits = [s for s in supervisor if "player exited" in s]
    check(len(exits) == 1, "the player exited once (the kill), not on keys or clicks: %s" % exits)
    check(any("player exited (status 137)" in s for s in supervisor),
          "the supervisor saw the SIGKILL (status 137): %s" % supervisor)
    check(any("player started (pid %d)" % second_pid in s for s in supervisor),
          "the supervisor started the second player")
    window = [f for kind, f in rows if kind == "window"]
    check(window and window[0].get("size") == [200, 150], "the window's size: %s" % window)

    # Titles: entry 0's from the playlist, entry 1's the scene file's name.
    titles = {}
    for kind, f in rows:
        if kind == "scene":
            titles.setdefault(int(f["entry"]), f["title"])
    check(titles.get(0) == "Kiosk test A", "entry 0: the playlist's title: %s" % titles.get(0))
    check(titles.get(1) == scenes["kiosk_b"]["name"],
          "entry 1: the scene's name as its title: %s" % titles.get(1))

    # The order of the scenes in the first player: A, B, A (the wrap), ...
    order = []
    for f in fr:
        if f["pid"] == first_pid and (f["pass"], f["entry"]) not in order:
            order.append((f["pass"], f["entry"]))
    check(order[:3] == [(0, 0), (0, 1), (1, 0)], "playlist order and wrap: %s" % order[:4])
    # The restarted player resumes the scene that was playing.
    restarted = [f for f in fr if f["pid"] == second_pid]
    check(restarted[0]["entry"] == state and restarted[0]["k"] == 0,
          "the restarted player resumes entry %d from its start (got entry %d, frame %d)"
          % (state, restarted[0]["entry"], restarted[0]["k"]))

    # 5. The pace, per play of a scene (a pid, a pass, an entry).
    plays = {}
    for f in fr:
        plays.setdefault((f["pid"], f["pass"], f["entry"]), []).append(f)
    cut = {max((key for key in plays if key[0] == pid), key=lambda k: (k[1], k[2]))
           for pid in (first_pid, second_pid)}
    intervals = []
    shown_frames = due_frames = 0
    for key, play in plays.items():
        name = play[0]["scene"]
        scene = scenes[name]
        n = scene["time"]["frames"]
        ks = [f["k"] for f in play]
        check(all(b > a for a, b in zip(ks, ks[1:])),
              "%s %s: frames strictly increasing (none twice, none out of order): %s"
              % (name, key, ks))
        check(ks[0] == 0 and play[0]["shown"] == 0.0, "%s %s: starts with frame 0" % (name, key))
        cameras = {tuple(f["camera"]) for f in play}
        check(len(cameras) == 1, "%s %s: one camera through the play (no key or drag moved "
              "it): %s" % (name, key, cameras))
        for f in play:
            expected_t = f["k"] * scene["time"]["frame_interval"]
            check(f["n"] == n and tftest.close(f["t"], expected_t, 1e-5),
                  "%s frame %d: time %g, expected %g" % (name, f["k"], f["t"], expected_t))
            check(tftest.close(f["due"], f["t"] - play[0]["t"], 1e-5),
                  "%s frame %d: due at %g s, its scene time %g s after the first"
                  % (name, f["k"], f["due"], f["t"]))
            check(f["shown"] >= f["due"] - 1e-6, "%s frame %d: shown at %.3f s, before its due "
                  "time %.3f s" % (name, f["k"], f["shown"], f["due"]))
            want = 1 if (name == "kiosk_a" and f["t"] >= 1.0 - 1e-9) else 0
            check(f["caption"] == want, "%s frame %d (t = %g): caption %d, expected %d"
                  % (name, f["k"], f["t"], f["caption"], want))
        if key not in cut:
            check(ks[-1] == n - 1, "%s %s: ends with its last frame (%d): %s"
                  % (name, key, n - 1, ks))
            intervals += [b["shown"] - a["shown"] for a, b in zip(play, play[1:])]
            shown_frames += len(play)
            due_frames += n
    check(len(intervals) >= 4, "enough complete plays to measure the pace (%d intervals)"
          % len(intervals))
    if intervals:
        median = statistics.median(intervals)
        print("pace: %d frames shown of %d due in %d complete plays; intervals: median %.3f s "
              "(target %.3f s), min %.3f s, max %.3f s"
              % (shown_frames, due_frames, len([k for k in plays if k not in cut]), median,
                 INTERVAL, min(intervals), max(intervals)))
        check(0.5 * INTERVAL <= median <= 1.5 * INTERVAL,
              "the median interval between frames %.3f s is within +-50 %% of %.3f s"
              % (median, INTERVAL))


def test_cache():
    """A second prepare of the same playlist computes nothing."""
    vtp = os.path.join(CACHE, [d for d in os.listdir(CACHE) if d.startswith("kiosk_a-")][0],
                       "core_0000.vtp")
    before = os.stat(vtp).st_mtime_ns
    r = subprocess.run([PYTHON, os.path.join(SCRIPTS, "museum_kiosk.py"), "prepare",
                        "--playlist", PLAYLIST, "--cache", CACHE, "--cli", tftest.CLI],
                       capture_output=True, text=True)
    check(r.returncode == 0 and r.stdout.count(": cached in ") == 2 and "computing" not in r.stdout,
          "a second prepare uses the cache: %s" % r.stdout)
    check(os.stat(vtp).st_mtime_ns == before, "the cached series is not written again")


def test_watchdog():
    """A hung player (SIGSTOP: alive, no frame) is killed by the supervisor's watchdog
    (TF_MUSEUM_WATCHDOG = 10 s here) and restarted; playback resumes."""
    os.makedirs(OUT, exist_ok=True)
    shutil.rmtree(CACHE, ignore_errors=True)
    if os.path.exists(LOG):
        os.remove(LOG)
    env = dict(os.environ, TWISTERFORGE_CLI=tftest.CLI, PVPYTHON=PVPYTHON,
               TF_MUSEUM_WATCHDOG="10")
    holder = hold_display()
    out = open(os.path.join(OUT, "museum.out"), "w")
    proc = subprocess.Popen(
        ["bash", os.path.join(SCRIPTS, "museum.sh"), "--playlist", PLAYLIST, "--cache", CACHE,
         "--log", LOG, "--size", "200x150", "--hold", "0"],
        env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        playing = wait_for(lambda fr: fr[1:], 60, "the player to show 2 frames")
        if not playing:
            return
        pid = playing[0]["pid"]
        os.kill(pid, signal.SIGSTOP)
        stopped_at = time.monotonic()
        resumed = wait_for(lambda fr: [f for f in fr if f["pid"] != pid][1:], 90,
                           "a player started after the hung one to show 2 frames")
        rows = parse_log()
        hung = [f["text"] for kind, f in rows if kind == "supervisor" and "hung" in f["text"]]
        check(len(hung) == 1, "the supervisor found the player hung once: %s" % hung)
        if resumed:
            print("watchdog: the hung player was replaced; frames again %.1f s after SIGSTOP"
                  % (time.monotonic() - stopped_at))
        check(not alive(pid), "the hung player (pid %d) was killed" % pid)
        r = subprocess.run(["bash", os.path.join(SCRIPTS, "museum.sh"), "--stop", "--cache",
                            CACHE], env=env, capture_output=True, text=True, timeout=30)
        check(r.returncode == 0, "museum.sh --stop: %s %s" % (r.stdout, r.stderr))
        check(proc.wait(timeout=20) == 0, "the supervisor exits 0 when stopped")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        out.close()
        release_display(holder)
        with open(os.path.join(OUT, "museum.out")) as f:
            print(f.read()[-2000:])


if len(sys.argv) > 1 and sys.argv[1] == "watchdog":
    test_watchdog()
else:
    test_pure_functions()
    test_kiosk()
    if os.path.isdir(CACHE) and os.path.isfile(os.path.join(CACHE, "kiosk.json")):
        test_cache()
tftest.finish()
