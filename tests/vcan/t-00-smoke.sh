# Smoke: the bus carries frames both ways between can-utils (classic, extended, RTR, and an
# FD frame when the link's MTU allows), so later failures are about the node, not the bus.
. "$(dirname "$0")/lib.sh"

start_candump dump.log
cansend "$IF" 123#DEADBEEF || fail "cansend classic"
cansend "$IF" 1ABCDEF0#0102 || fail "cansend extended"
cansend "$IF" 321#R || fail "cansend rtr"
mtu=$(ip link show dev "$IF" | sed -n 's/.* mtu \([0-9]*\).*/\1/p')
fd=0
if [ "${mtu:-16}" -ge 72 ]; then
  cansend "$IF" 456##111223344556677889900AABB || fail "cansend fd"
  fd=1
fi
want=$((3 + fd))
wait_lines dump.log "$IF" "$want" 5 || { cat dump.log; fail "candump saw $(grep -c . dump.log) of $want frames"; }
grep -q "$IF 123#DEADBEEF" dump.log || fail "classic frame not seen"
grep -q "$IF 1ABCDEF0#0102" dump.log || fail "extended frame not seen"
grep -q "$IF 321#R" dump.log || fail "rtr frame not seen"
[ $fd = 0 ] || grep -qE "$IF 456##[0-9A-F]11223344556677889900AABB" dump.log || { cat dump.log; fail "fd frame not seen"; }
cleanup
pass "round trip of $want frames on $IF (mtu $mtu, fd $fd)"
