#!/usr/bin/env bash
# run_mpi.sh N PROGRAM ARGS...: PROGRAM as N ranks on this machine (more ranks than cores allowed,
# no core binding, root allowed as in CI containers); 77 (ctest: skipped) without mpirun.
command -v mpirun >/dev/null || { echo "SKIP: no mpirun (scripts/setup.sh installs openmpi-bin)"; exit 77; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
n=$1
shift
exec mpirun --oversubscribe --bind-to none -n "$n" "$@"
