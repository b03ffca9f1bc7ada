#!/usr/bin/env bash
# A gait table on a SLURM cluster: `sbatch scripts/slurm/table.sbatch` from the repository, after
# scripts/setup.sh and a Release build (build/gaitlab) on a file system every node sees.
# Every rank runs the same command (lib/cluster.h): rank 0 hands out the rollouts and writes the
# files; each rank runs --threads rollouts at a time. Resubmitting after a failure (a node lost, the
# time limit) continues where the job stopped: RESUME=--resume sbatch scripts/slurm/table.sbatch.
#SBATCH --job-name=gaitlab-table
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=4
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=gaitlab-table-%j.log
set -euo pipefail
ROBOT=${ROBOT:-hyq}
OUT=${OUT:-table_$ROBOT}
# Open MPI's mpirun reads the allocation from SLURM (no host file): one rank per task (16 here),
# each free to use its task's cores (--bind-to none: the default binds a rank to one core, which
# would put all its threads there). `srun --mpi=pmix build/gaitlab ...` works as well where SLURM
# has PMIx.
mpirun --bind-to none \
  build/gaitlab table --robot "$ROBOT" --threads "$SLURM_CPUS_PER_TASK" --out "$OUT" --quiet ${RESUME:-}
