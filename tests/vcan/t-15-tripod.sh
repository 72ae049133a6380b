# Six legs, tripod gait: every node walks and each leg's stage follows the tripod.
. "$(dirname "$0")/lib.sh"
N=6
start_candump dump.log
start_nodes $N
wait_nodes dump.log $N 20 || fail "not every node sent a heartbeat (see node*.err)"
bg master gaitmaster -i "$IF" --legs $N --start --gait tripod --period 1.0 --speed 0.2
wait_walking dump.log $N 30 || fail "not every node walks"
sleep 6 # six gait cycles of walking for the stage check
stop_master || fail "gaitmaster"
stop_nodes $N 10 || fail "nodes did not stop cleanly on SIGTERM"
kill "$PID_candump"; sleep 0.2
vcancheck walking dump.log "$(node_list $N)" || fail "walking"
vcancheck stages dump.log "$(node_list $N)" --legs $N --tol "${LEG_VCAN_STAGE_TOL:-0.04}" || fail "stages do not follow the tripod"
if vcancheck stages dump.log "$(node_list $N)" --legs $N --shift 1 >shift.out; then
  cat shift.out; fail "the stage check passed against the wrong legs"
fi
echo "ok   the stage check fails against the wrong legs, as it must"
show_summaries $N
cleanup
pass "6 legs walked the tripod"
