#!/usr/bin/env bash
# The museum kiosk: plays a playlist of tornado scenes full screen, in real time, forever.
#
#   scripts/museum.sh [--playlist FILE] [--cache DIR] [--size full|WxH] [--log FILE]
#                     [--hold S] [--speed X]
#   scripts/museum.sh --stop [--cache DIR]
#
#   --playlist FILE  the scenes and their captions (default: Data/museum/playlist.txt)
#   --cache DIR      where the scenes are computed once (default: output/museum)
#   --size full|WxH  full screen (default) or a window of W x H pixels
#   --log FILE       append a line per frame shown (and each restart) to FILE
#   --hold S         seconds the last frame of a scene stays (default 1.5)
#   --speed X        playback speed, 1 = real time (default)
#   --stop           stop the kiosk running on DIR (its supervisor and its player)
#
# First computes every scene of the playlist into DIR with the command line (twisterforge run;
# a scene already there from an earlier start is kept unless its file or the program
# changed), then plays them with pvpython's render window (scripts/museum_kiosk.py play:
# no panels, no menus, keys and mouse do nothing) and supervises it: when the player exits
# for any reason but bad options (a crash, a kill, the X server going away) it is started
# again, after 1 s, doubling up to 60 s while it keeps failing within a minute of its start
# (back to 1 s once it ran for a minute); it resumes the scene it was playing. A player that
# stopped showing frames (hung: no heartbeat for TF_MUSEUM_WATCHDOG s, default 120) is killed
# and restarted the same way. Ctrl+C, SIGTERM or
# `scripts/museum.sh --stop` end the kiosk. TWISTERFORGE_CLI, TWISTERFORGE_PLUGIN and PVPYTHON
# name the programs (default: the build's twisterforge and TwisterForge plug-in, whose look the
# kiosk shows, built when missing, and Debian's pvpython).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

usage() {
  sed -n '4,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}

playlist="$TF_ROOT/Data/museum/playlist.txt"
cache="$TF_ROOT/output/museum"
log=""
stop=0
play_options=()
while [ $# -gt 0 ]; do
  case "$1" in
    --playlist|--cache|--size|--log|--hold|--speed)
      [ $# -ge 2 ] || { usage >&2; exit 2; }
      option="$1" value="$2"; shift 2 ;;
    --playlist=*|--cache=*|--size=*|--log=*|--hold=*|--speed=*)
      option="${1%%=*}" value="${1#*=}"; shift ;;
    --stop) stop=1; shift; continue ;;
    -h|--help) usage; exit 0 ;;
    *) echo "museum: unknown argument $1" >&2; usage >&2; exit 2 ;;
  esac
  case "$option" in
    --playlist) playlist="$value" ;;
    --cache) cache="$value" ;;
    --log) log="$value"; play_options+=(--log "$value") ;;
    *) play_options+=("$option" "$value") ;;
  esac
done
mkdir -p "$cache"
cache="$(cd "$cache" && pwd)"
pidfile="$cache/museum.pid"

running() {  # the pid of the kiosk running on this cache, if any
  local pid
  pid="$(cat "$pidfile" 2>/dev/null || true)"
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then echo "$pid"; fi
}

if [ $stop -eq 1 ]; then
  pid="$(running)"
  if [ -z "$pid" ]; then echo "museum: no kiosk is running on $cache"; exit 0; fi
  kill -TERM "$pid"
  # Stopped once its pid file is gone (its last act; a stopped supervisor may linger as a
  # zombie until its parent reaps it).
  for _ in $(seq 200); do
    if [ ! -e "$pidfile" ] || ! kill -0 "$pid" 2>/dev/null; then echo "museum: stopped"; exit 0; fi
    sleep 0.1
  done
  echo "museum: the kiosk (pid $pid) did not stop in 20 s" >&2
  exit 1
fi
if [ -n "$(running)" ]; then
  echo "museum: a kiosk is already running on $cache (pid $(running)): scripts/museum.sh --stop" >&2
  exit 1
fi

# A player whose heartbeat (a file it touches every frame, and every second while it waits)
# is older than this is hung, and killed (then restarted as after a crash). Only once it
# began its first scene: its start (ParaView's loading, the window) is not timed.
watchdog="${TF_MUSEUM_WATCHDOG:-120}"
case "$watchdog" in
  ''|*[!0-9]*|0) echo "museum: TF_MUSEUM_WATCHDOG must be whole seconds >= 1" >&2; exit 2 ;;
esac
heartbeat="$cache/kiosk-heartbeat"

if [ -z "${DISPLAY:-}" ]; then
  echo "museum: no X display (DISPLAY is not set): start the kiosk in the screen's session" >&2
  exit 1
fi

cli="${TWISTERFORGE_CLI:-}"
plugin="${TWISTERFORGE_PLUGIN:-}"
targets=()
if [ -z "$cli" ]; then cli="$TF_BUILD/bin/twisterforge"; targets+=(twisterforge); fi
if [ -z "$plugin" ]; then
  plugin="$TF_BUILD/lib/paraview-plugins/TwisterForge/TwisterForge.so"; targets+=(TwisterForge)
fi
if [ ${#targets[@]} -gt 0 ]; then
  if [ ! -x "$cli" ] || [ ! -f "$plugin" ] || [ ! -f "$TF_BUILD/build.ninja" ]; then
    tf_build >&2
  else
    cmake --build "$TF_BUILD" --target "${targets[@]}" >&2
  fi
fi
pvpython="${PVPYTHON:-}"
if [ -z "$pvpython" ]; then
  if [ -x /usr/bin/pvpython ]; then pvpython=/usr/bin/pvpython; else pvpython=pvpython; fi
fi
player="$TF_ROOT/scripts/museum_kiosk.py"

# 1. Every scene computed once, into the cache (Debian's Python; no ParaView session).
/usr/bin/python3 "$player" prepare --playlist "$playlist" --cache "$cache" --cli "$cli"

# 2. The player, supervised.
say() {
  echo "museum: $*" >&2
  if [ -n "$log" ]; then
    printf '{"event": "supervisor", "pid": %d, "wall": %s, "text": "%s"}\n' \
      $$ "$(date +%s.%N)" "$*" >> "$log"
  fi
}
child=""
sleeper=""
stopping=0
on_signal() {
  stopping=1
  if [ -n "$child" ]; then kill -TERM "$child" 2>/dev/null || true; fi
  if [ -n "$sleeper" ]; then kill -TERM "$sleeper" 2>/dev/null || true; fi
}
trap on_signal INT TERM HUP
trap 'rm -f "$pidfile"' EXIT
echo $$ > "$pidfile"

delay=1
while [ $stopping -eq 0 ]; do
  started=$SECONDS
  rm -f "$heartbeat"
  "$pvpython" "$player" play --cache "$cache" --plugin "$plugin" "${play_options[@]}" &
  child=$!
  say "player started (pid $child)"
  rc=0
  while [ $stopping -eq 0 ] && kill -0 "$child" 2>/dev/null; do
    sleep 2 &
    sleeper=$!
    wait "$sleeper" || true
    sleeper=""
    beat="$(stat -c %Y "$heartbeat" 2>/dev/null || true)"
    if [ -n "$beat" ]; then
      age=$(( $(date +%s) - beat ))
      if [ $age -gt "$watchdog" ] && kill -0 "$child" 2>/dev/null; then
        say "player hung (no heartbeat for $age s): killing it"
        kill -KILL "$child" 2>/dev/null || true
      fi
    fi
  done
  if [ $stopping -ne 0 ]; then  # told to stop: SIGTERM was sent; a hung player gets SIGKILL
    for _ in $(seq 50); do kill -0 "$child" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$child" 2>/dev/null || true
  fi
  wait "$child" || rc=$?
  # A signal interrupts wait (rc > 128) while the player may still run: wait for its end.
  while kill -0 "$child" 2>/dev/null; do rc=0; wait "$child" || rc=$?; done
  child=""
  [ $stopping -eq 0 ] || break
  if [ $rc -eq 2 ]; then  # argparse: the options are wrong, a restart would not help
    say "player refused its options (status 2): not restarting"
    exit 2
  fi
  if [ $((SECONDS - started)) -ge 60 ]; then delay=1; fi
  say "player exited (status $rc): restart in $delay s"
  sleep "$delay" &
  sleeper=$!
  wait "$sleeper" || true
  sleeper=""
  if [ $delay -lt 60 ]; then delay=$((delay * 2 > 60 ? 60 : delay * 2)); fi
done
say "stopped"
