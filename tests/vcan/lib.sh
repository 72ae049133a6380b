# Helpers shared by the vcan scripts (POSIX sh: they run under busybox in the VM and under
# any /bin/sh on a host). Each script runs in its own work folder ($LEG_VCAN_WORK) on the
# bus $LEG_VCAN_IF and exits 0 on pass, non-zero on the first failed check.
IF=${LEG_VCAN_IF:-vcan0}
PIDS=""

fail() {
  echo "FAIL: $*"
  cleanup
  exit 1
}

pass() { echo "ok: $*"; }

# Start a background program, remember its pid for cleanup: bg NAME CMD...
bg() {
  name=$1; shift
  "$@" >"$name.out" 2>"$name.err" &
  eval "PID_$name=$!"
  PIDS="$PIDS $!"
}

pid_of() { eval "echo \$PID_$1"; }

cleanup() {
  for p in $PIDS; do kill "$p" 2>/dev/null; done
  for p in $PIDS; do wait "$p" 2>/dev/null; done
  PIDS=""
}

# Wait until FILE holds at least N lines matching REGEX, or SECS pass: wait_lines FILE REGEX N SECS
wait_lines() {
  i=0
  while [ "$i" -lt $(($4 * 10)) ]; do
    c=$(grep -cE "$2" "$1" 2>/dev/null || true)
    [ "${c:-0}" -ge "$3" ] && return 0
    sleep 0.1
    i=$((i + 1))
  done
  return 1
}

# Start candump on the bus with kernel timestamps, log in candump -l format to FILE.
start_candump() {
  candump -L "$IF" >"$1" 2>"$1.err" &
  PID_candump=$!
  PIDS="$PIDS $!"
  sleep 0.2
}

trap 'cleanup; exit 2' INT TERM
