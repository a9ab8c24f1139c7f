#!/usr/bin/env bash
# Runs a command under `xvfb-run -a`, up to 5 times when the X server was not usable ("bad X
# server connection": xvfb-run -a can lose a race for a display number to another X server
# starting at the same moment, or hand over a server that is not ready yet). Any other failure
# is the command's own and is returned at once, with its output. Each attempt starts its
# search for a free display at a random number, so that two tests (or two checkouts) starting
# at once do not race for the same one.
set -u
XVFB_RUN="$1"; shift
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
for attempt in 1 2 3 4 5; do
  "$XVFB_RUN" -a -n $((200 + RANDOM % 2000)) "$@" > "$log" 2>&1
  rc=$?
  if [ $rc -eq 0 ] || ! grep -q "bad X server connection" "$log"; then
    cat "$log"
    exit $rc
  fi
  echo "xvfb_retry: attempt $attempt: the X server was not usable, retrying" >&2
  sleep $((2 * attempt))
done
cat "$log"
exit $rc
