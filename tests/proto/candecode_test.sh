#!/bin/sh
# candecode: decoded output of a sample log, the report of its bad line, and the exit codes.
#   candecode_test.sh CANDECODE DATADIR WORKDIR
set -u
bin=$1 data=$2 work=$3
mkdir -p "$work"
fail=0
check() { # what expected actual
  if [ "$2" != "$3" ]; then echo "FAIL: $1: expected '$2', got '$3'"; fail=1; fi
}
"$bin" "$data/sample.log" >"$work/out" 2>"$work/err"
check "exit code with a bad line" 1 $?
cmp -s "$work/out" "$data/sample.decoded" || { echo "FAIL: output differs:"; diff "$data/sample.decoded" "$work/out"; fail=1; }
check "bad line report" "candecode: $data/sample.log:2:47: too many data bytes" "$(cat "$work/err")"
# stdin, as in candump -L vcan0 | candecode; --strict stops at the bad line
grep -v '^(1700000000.001000) vcan0 080#0040C4090100030100 $' "$data/sample.log" | "$bin" >"$work/out2" 2>"$work/err2"
check "exit code of a clean log on stdin" 0 $?
check "frames decoded from stdin" "$(wc -l <"$data/sample.decoded")" "$(wc -l <"$work/out2")"
"$bin" --strict "$data/sample.log" >"$work/out3" 2>/dev/null
check "exit code --strict" 1 $?
check "--strict stops at line 2" 1 "$(wc -l <"$work/out3")"
"$bin" --help >/dev/null; check "exit code --help" 0 $?
"$bin" --version | grep -q '^candecode [0-9]'; check "--version" 0 $?
"$bin" --bogus >/dev/null 2>&1; check "exit code of a bad option" 2 $?
"$bin" "$work/does-not-exist" >/dev/null 2>&1; check "exit code of a missing file" 3 $?
[ $fail -eq 0 ] && echo "candecode: all checks passed"
exit $fail
