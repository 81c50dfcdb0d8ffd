#!/bin/bash
# The driver as a SLURM batch job, its lifetimes on worker jobs it submits itself:
#
#   sbatch scripts/slurm-driver.sbatch DB RUN-ARGUMENTS...
#   sbatch scripts/slurm-driver.sbatch /scratch/$USER/paper.db --conditions all --seeds 1-20
#
# Submit it from the environment lamarckctl is installed in (sbatch passes it on to the job, and
# the job passes it on to its worker jobs). The store DB must be on the local disk of the node
# the job runs on. At the time limit (or on scancel) SLURM sends SIGTERM to the driver, which
# stops like Ctrl-C: runs `interrupted`, worker jobs cancelled, exit 143. Submit the job again
# with the same arguments, or with `resume`, to continue.
#SBATCH --job-name=lamarck-driver
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
set -euo pipefail
DB=$1
shift
# exec: the driver itself receives SLURM's signals, not a shell in front of it.
exec lamarckctl --db "$DB" run --cluster "slurm:${LAMARCK_WORKER_JOBS:-8}" "$@"
