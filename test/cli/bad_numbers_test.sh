#!/usr/bin/env bash
# Bad numbers and unwritable outputs on the command line (issue 9 §5): each must end with one
# error line naming the option and a non-zero exit; a good --out appears whole, with no
# temporary left beside it.
# usage: bad_numbers_test.sh GAITLAB_BINARY SOURCE_DIR
set -u
G=$1
export GAITLAB_DATA=$2/data
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0

# rejects NAME WORD ARGS...: non-zero exit, exactly one stderr line, containing WORD.
rejects() {
  local name=$1 word=$2
  shift 2
  "$G" "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  local lines
  lines=$(grep -c . "$T/err")
  if [ $rc -ne 0 ] && [ "$lines" -eq 1 ] && grep -qF -- "$word" "$T/err"; then
    echo "PASS $name"
  else
    echo "FAIL $name (rc=$rc, $lines lines):"; cat "$T/err"; fail=1
  fi
}

rejects sim_step_tiny sim.step simulate --duration 0.1 --set sim.step=1e-300
rejects control_period_tiny sim.control_period simulate --duration 0.1 --set sim.control_period=1e-300
rejects push_nan --push simulate --duration 0.1 --push 0.1,nan,0,0.1
rejects push_zero_duration --push simulate --duration 0.1 --push 0.1,10,0,0
rejects drop_height_nan "drop height" contact drop --height nan --duration 0.1
rejects wcpg_f_tiny wcpg.f simulate --duration 0.1 --set wcpg.f=1e-300
rejects stiffness_huge contact.stiffness simulate --duration 0.1 --set contact.stiffness=1e308
rejects out_dev_full /dev/full simulate --duration 0.1 --out /dev/full
rejects out_missing_dir "$T/no/such/dir/sim.csv" simulate --duration 0.1 --out "$T/no/such/dir/sim.csv"
rejects seed_negative --seed simulate --duration 0.1 --seed -1

# A good --out: the CSV is complete (header + one row per 1 ms tick) and alone in its folder.
mkdir "$T/ok"
if "$G" simulate --duration 0.1 --out "$T/ok/sim.csv" >/dev/null 2>"$T/err" && [ "$(ls "$T/ok" | wc -l)" -eq 1 ] &&
  [ "$(wc -l <"$T/ok/sim.csv")" -eq 101 ]; then
  echo "PASS out_atomic"
else
  echo "FAIL out_atomic:"; cat "$T/err"; ls -la "$T/ok"; fail=1
fi
exit $fail
