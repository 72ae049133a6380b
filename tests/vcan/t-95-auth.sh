# The authenticated mode on a bus (proto/auth.md): four legs with the robot's key walk with a
# gait master that signs (gaitmaster --key). A device without the key then sends, while they
# walk: unsigned STOP and RESET, STOP with an AUTH frame of a random MAC, AUTH frames of every
# wrong length, exact replays of recorded GAIT_CLOCK and NODE_CMD pairs, and a second of a
# master signing with another key (canplayer): every leg walks on and counts each under its
# reason. Then the legs are restarted with the master gone and the whole recorded session
# (the master's frames, its challenge answers among them) is played onto the bus with
# canplayer: nothing moves (every HEARTBEAT says PREOP, no frame is accepted).
# transports: vcan
. "$(dirname "$0")/lib.sh"
N=4
command -v canplayer >/dev/null 2>&1 || skip "canplayer not here"
printf '6c65676e6f64652d7663616e2d6b6579\n' >robot.key # a test key: never a robot's
printf '00112233445566778899aabbccddeeff\n' >other.key # key id 3; robot.key's is 2
rm -f counter.* robot.key.slot*.counter other.key.slot*.counter
export LEGCTL_OPTS="--key robot.key"

# legnode refuses a bad key file before it touches the bus, naming file, line and column.
printf '6c65676e6f64652d7663616e2d6b65\n' >short.key
legnode -i "$IF" -n 1 --key short.key 2>short.err && fail "legnode took a short key file"
grep -q 'short.key:1:31: ' short.err || fail "bad key file message: $(cat short.err)"
echo "ok   a short key file: $(cat short.err)"

# Legs 1..N with the key, each with its own challenge counter file (kept across restarts).
start_keyed() {
  local i
  for i in $(seq 1 $N); do
    bg "node$i" legnode -i "$(node_if "$i")" -n "$i" -c $N -p "params.$i" -v --key robot.key \
      --counter "counter.$i"
  done
}
start_candump dump.log
start_keyed
wait_nodes dump.log $N 20 || fail "not every node sent a heartbeat (see node*.err)"
bg master gaitmaster -i "$IF" --key robot.key --start --gait walk --period 1.0 --speed 0.3
wait_walking dump.log $N 30 || fail "not every node walks with the signing master"
sleep 2
# What the device saw on the bus: the master's frames with their AUTH frames.
awk '{ split($3, a, "#"); id = ("0x" a[1]) + 0; fc = int(id / 128)
       if (fc == 1 || fc == 2 || fc == 3 || fc == 4 || fc == 8 || fc == 11) print }' dump.log \
  >seen.log
clock=$(grep -m 1 -A 1 ' 080#' seen.log | tail -n 1 | grep ' 200#' >/dev/null &&
  grep -m 1 -A 1 ' 080#' seen.log | awk '{print $3}' | tr '\n' ' ')
[ -n "$clock" ] || fail "no GAIT_CLOCK followed by its AUTH frame on the bus"
start=$(grep -m 1 -A 1 ' 180#01' seen.log | awk '{print $3}' | tr '\n' ' ')
set -- $start
[ $# = 2 ] && case $2 in 200#*) ;; *) false ;; esac || fail "no START with its AUTH frame recorded"
start_f=$1 start_a=$2
kid=$(echo "$start_a" | cut -c5-6)
kid=$(( (0x$kid >> 6) & 3 ))
echo "     recorded: START $start_f $start_a (key id $kid), clock pair $clock"

# A frame and its AUTH frame back to back, as a sender puts them on the bus (two cansend
# runs can lie further apart than the 20 ms a leg holds a frame for its AUTH).
pair() {
  printf '(1.000000) %s %s\n(1.000100) %s %s\n' "$IF" "$1" "$IF" "$2" >pair.log
  canplayer -I pair.log || fail "canplayer pair.log"
}
cansend "$IF" 7F0#01 # marker: the attack starts
for k in 1 2 3 4 5; do
  cansend "$IF" 180#02                    # STOP, unsigned
  cansend "$IF" 180#03                    # RESET, unsigned
  # STOP with an AUTH frame of a random MAC: slot 0, the key id seen, and a freshness value
  # 300 above the newest on the bus (fresh for two seconds: only the MAC is wrong)
  last=$(grep ' 200#' dump.log | tail -n 1 | cut -d'#' -f2)
  fv=$(( (0x$(echo "$last" | cut -c5-6)$(echo "$last" | cut -c3-4) + 300) % 65536 ))
  pair 180#02 "200#$(printf '%02X%02X%02X' $((3 | kid << 6)) $((fv % 256)) $((fv / 256)))$(head -c 5 /dev/urandom | od -An -tx1 | tr -d ' \n')"
  pair "$start_f" "$start_a" # the START of seconds ago, again
  # the newest GAIT_CLOCK and its AUTH frame, again at once (a few values behind: replay)
  set -- $(grep -A 1 ' 080#' dump.log | tail -n 2 | awk '{print $3}')
  case ${2:-} in 200#*) pair "$1" "$2" ;; esac
  sleep 0.1
done
for len in 0 1 2 3 4 5 6 7; do # AUTH frames of every wrong length
  cansend "$IF" "200#$(head -c $len /dev/zero | od -An -tx1 | tr -d ' \n')"
done
# A master with another key: one second of its frames, played onto the bus.
gaitmaster --dry-run -i "$IF" --key other.key --gait walk --period 1.0 --speed 0.3 --start \
  -d 1 --lead 0 -o other.log 2>other.err || fail "gaitmaster --dry-run: $(cat other.err)"
canplayer -I other.log || fail "canplayer other.log"
cansend "$IF" 7F1#01 # marker: the attack is over
sleep 3
vcancheck walking dump.log "$(node_list $N)" --from-marker 7F1 --within 3 ||
  fail "not every leg walks on after the forgeries"
# No leg taken out of operation after the attack began: a STOP or RESET taken shows as PREOP
# or INIT. (STANDING and back is a clock gone stale for a moment, as in a starved VM: the
# clock ladder, which the summaries' busy and missed_ticks figures explain.)
awk '$3 ~ /^7F0#/ { on = 1 } on && $3 ~ /^70[1-9]#/ {
       split($3, a, "#"); st = ("0x" substr(a[2], 1, 2)) % 16
       if (st < 2) { print "node " substr(a[1], 3) " in state " st " during the attack"; bad = 1 } }
     END { exit bad }' dump.log || fail "a forged frame took a leg out of operation"
stop_master || fail "gaitmaster"
echo "     master: $(grep signed master.err)"
stop_nodes $N 10 || fail "nodes did not stop cleanly"
for i in $(seq 1 $N); do
  line=$(grep 'auth on' "node$i.err") || fail "node $i has no auth summary: $(tail -n 3 node$i.err)"
  echo "$line"
  count() { echo "$line" | sed -n "s/.* $1 \([0-9]*\).*/\1/p"; }
  [ "$(count truncated)" -ge 8 ] || fail "node $i: not every short AUTH refused as truncated"
  # The five random MACs, five old STARTs and five newest clock pairs: bad_mac, replay within
  # the window, out_of_window beyond it, or not_synced when it came while the leg was out of
  # sync with the slot. Four refusals in a row make a leg ask the slot again (proto/auth.md,
  # "Sync"): in a starved guest, whose late ticks take the attack's pairs together with no
  # genuine frame between them, a random MAC then finds the slot out of sync. A stale clock
  # makes a leg forget the slot for a moment too. At least one MAC is always computed.
  [ "$(count bad_mac)" -ge 1 ] || fail "node $i: no random MAC refused as bad_mac"
  [ $(($(count bad_mac) + $(count replay) + $(count out_of_window) + $(count not_synced))) \
    -ge 15 ] || fail "node $i: the forged and replayed AUTH frames were not all refused"
  [ "$(count key_id)" -gt 50 ] || fail "node $i did not refuse the other key's frames as key_id"
done
echo "ok   every forgery refused and counted; the legs walked on"

# The recorded session played back to legs restarted (their counter files went on: new
# nonces), with no master on the bus: its first 8 s (the challenge answers, the STARTs and
# walking), with its timing.
kill "$PID_candump"; sleep 0.2
start_candump replay.log
start_keyed
wait_nodes replay.log $N 20 || fail "the restarted nodes sent no heartbeat"
cansend "$IF" 7F2#01 # marker: the playback starts
awk '{ t = substr($1, 2) + 0; if (NR == 1) t0 = t; if (t - t0 < 8) print }' seen.log >first.log
canplayer -I first.log || fail "canplayer first.log"
sleep 1
stop_nodes $N 10 || fail "nodes did not stop cleanly after the playback"
kill "$PID_candump"; sleep 0.2
awk '$3 ~ /^7F2#/ { on = 1 } on && $3 ~ /^70[1-9]#/ {
       split($3, a, "#"); b = ("0x" substr(a[2], 1, 2)) + 0; hb++
       if (b % 16 != 1) { print "node " substr(a[1], 3) " in state " (b % 16) " during the playback"; bad = 1 }
       if (int(b / 16) % 4 != 1) { print "node " substr(a[1], 3) " not in the authenticated mode"; bad = 1 } }
     END { if (hb < 4) { print "no heartbeat during the playback"; bad = 1 }; exit bad }' replay.log ||
  fail "the playback moved a leg"
for i in $(seq 1 $N); do
  line=$(grep 'auth on' "node$i.err" | tail -n 1)
  echo "$line"
  acc=$(echo "$line" | sed -n 's/.* accepted \([0-9]*\).*/\1/p')
  [ "${acc:-1}" = 0 ] || fail "node $i accepted $acc frames of the playback"
done
echo "     playback: $(wc -l <first.log) frames of the recorded session"
cleanup
pass "authenticated legs refused forged, replayed and foreign-key frames and a played-back session"
