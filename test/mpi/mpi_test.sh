#!/usr/bin/env bash
# gaitlab under mpirun (lib/cluster.h, lib/mpi/mpi_cluster.h), on one machine with
# `mpirun --oversubscribe -n 3`:
#   determinism    learn, table, evaluate and stress give the single process's results (every
#                  file, less its wall-clock figures) at 1, 2 and 3 ranks
#   killed_worker  a worker rank killed mid-run ends the job with an error naming that rank; rerun
#                  with --resume (at another rank count), the result is the uninterrupted one
# Skipped (77) when the build or the machine has no MPI.
# usage: mpi_test.sh GAITLAB_BINARY SOURCE_DIR MODE
G=$1 SRC=$2 MODE=$3
source "$SRC/test/cli/lib.sh"
SAME="python3 $SRC/test/mpi/same_results.py"

command -v mpirun >/dev/null || { echo "SKIP: no mpirun (scripts/setup.sh installs openmpi-bin)"; exit 77; }
# A build without MPI refuses to run as N ranks: that says whether this one has it.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI containers run as root
MPI=(mpirun --oversubscribe --bind-to none)
if "${MPI[@]}" -n 2 "$G" info --robot hyq 2>&1 | grep -q "this build has no MPI"; then
  echo "SKIP: gaitlab was built without MPI (install libopenmpi-dev and reconfigure)"; exit 77
fi

LEARN=(learn --speed 1 --rollouts 6 --episode 2.5 --threads 1 --quiet --set learn.settle=1.5)
LEARN_FILES=(policy.json learning_curve.csv impedance.csv learn.json checkpoint.json)

case "$MODE" in
determinism)
  # learn: 4 updates with the validation runs (also a distributed batch)
  "$G" "${LEARN[@]}" --updates 4 --set learn.validate=2 --out "$T/learn1" >/dev/null || bad "learn, one process"
  for n in 1 2 3; do
    if "${MPI[@]}" -n $n "$G" "${LEARN[@]}" --updates 4 --set learn.validate=2 --out "$T/learn_n$n" >"$T/out$n" 2>"$T/err$n" &&
       $SAME "$T/learn1" "$T/learn_n$n" "${LEARN_FILES[@]}"; then
      ok "learn at $n ranks = one process"; else bad "learn at $n ranks = one process ($(tail -3 "$T/err$n"))"; fi
  done
  # only the lead prints: one summary line per run, whatever the rank count
  check "learn at 3 ranks prints once" [ "$(grep -c 'noiseless cost' "$T/out3")" -eq 1 ]

  # table: two speeds, 2 updates each, then its speed model and gait table
  TSET=(--set learn.updates=2 --set learn.rollouts=4 --set learn.episode=2.5 --set learn.settle=1.5 --set learn.validate=0)
  "$G" table --speeds 0.5,1.0 --threads 1 --quiet --out "$T/table1" "${TSET[@]}" >/dev/null || bad "table, one process"
  if "${MPI[@]}" -n 3 "$G" table --speeds 0.5,1.0 --threads 1 --quiet --out "$T/table3" "${TSET[@]}" >/dev/null &&
     $SAME "$T/table1" "$T/table3" model.json gait_table.json gait_table.csv runtime.json table.json \
       policies/speed_0.50/policy.json policies/speed_1.00/policy.json policies/speed_1.00/learning_curve.csv; then
    ok "table at 3 ranks = one process"; else bad "table at 3 ranks = one process"; fi

  # evaluate: the table's model at two speeds (8 runs)
  E=(evaluate --model "$T/table1/model.json" --speeds 0.6,0.9 --duration 2.5 --threads 1 --json)
  mkdir -p "$T/eval1" "$T/eval3"
  "$G" "${E[@]}" >"$T/eval1/eval.json" || bad "evaluate, one process"
  if "${MPI[@]}" -n 3 "$G" "${E[@]}" >"$T/eval3/eval.json" && $SAME "$T/eval1" "$T/eval3" eval.json; then
    ok "evaluate at 3 ranks = one process"; else bad "evaluate at 3 ranks = one process"; fi

  # stress: three scenarios spread over the ranks
  S=(stress --robot hyq --speed 1 --scenarios latency,torque_limit,push_lateral --seeds 1 --bisections 2 --duration 3 --threads 1)
  "$G" "${S[@]}" --out "$T/stress1" >/dev/null || bad "stress, one process"
  for n in 2 3; do
    if "${MPI[@]}" -n $n "$G" "${S[@]}" --out "$T/stress$n" >/dev/null && $SAME "$T/stress1" "$T/stress$n" stress.json stress.md; then
      ok "stress at $n ranks = one process"; else bad "stress at $n ranks = one process"; fi
  done
  ;;

killed_worker)
  U=(--updates 7 --set learn.validate=0)
  "$G" "${LEARN[@]}" "${U[@]}" --out "$T/whole" >/dev/null || bad "learn, uninterrupted"
  "${MPI[@]}" -n 3 "$G" "${LEARN[@]}" "${U[@]}" --out "$T/cut" >/dev/null 2>"$T/cut.err" &
  job=$!
  # wait for two updates in the checkpoint, then kill -9 rank 2 (its environment names it)
  for _ in $(seq 600); do
    python3 -c "import json,sys; sys.exit(0 if len(json.load(open(sys.argv[1]))['curve']) >= 2 else 1)" \
      "$T/cut/checkpoint.json" 2>/dev/null && break
    sleep 0.1
  done
  victim=""
  for p in $(pgrep -f -- "--out $T/cut"); do  # this job's ranks only (another test may run mpirun beside it)
    tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=2 && victim=$p
  done
  [ -n "$victim" ] && kill -9 "$victim"
  wait $job
  rc=$?
  done_before=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['curve']) - 1)" "$T/cut/checkpoint.json")
  if [ -n "$victim" ] && [ $rc -ne 0 ] && grep -q "rank 2" "$T/cut.err" && [ "$done_before" -lt 7 ]; then
    ok "a killed rank ends the job naming it (rc $rc after $done_before of 7 updates)"
  else
    bad "a killed rank ends the job naming it (victim '$victim', rc $rc, $done_before updates: $(cat "$T/cut.err"))"
  fi
  # resumed at 2 ranks: the uninterrupted result
  if "${MPI[@]}" -n 2 "$G" "${LEARN[@]}" "${U[@]}" --out "$T/cut" --resume >"$T/resume.out" 2>&1 &&
     $SAME --ignore resumed_from "$T/whole" "$T/cut" policy.json learning_curve.csv impedance.csv learn.json checkpoint.json; then
    ok "--resume after the killed rank = the uninterrupted run"; else bad "--resume after the killed rank ($(tail -3 "$T/resume.out"))"; fi
  ;;
*)
  echo "usage: mpi_test.sh GAITLAB SOURCE_DIR determinism|killed_worker" >&2; exit 2 ;;
esac
finish
