#!/usr/bin/env bash
# Slurm batch script: one Stratum run (a sweep, a Brazilian or a UCS case) spread over MPI ranks
# (issue 10, docs/mpi.md). Each rank runs whole specimens with its OpenMP threads; rank 0 hands out
# the specimens and writes summary.json. Copy it, set the resources and the case, then:
#
#   sbatch tools/slurm_sweep.sh cases/brazilian/table3_case2_slit_fraction.toml out/case2
#
# Resubmitting the same command after a time-out or a node failure resumes the run: --resume skips
# the specimens whose result file (beta_XX/seed_N/disc_result.json) the earlier job wrote.
#
# Sizing: the specimens are the unit of work, so more ranks x threads than specimens leaves cores
# idle. 2-4 threads per rank (one specimen per thread) keeps the number of ranks, and so the
# genesis broadcasts, small; SLURM_CPUS_PER_TASK threads per rank below.
#SBATCH --job-name=stratum-sweep
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=16
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --output=stratum-%j.log
set -euo pipefail

case_file=${1:?usage: sbatch tools/slurm_sweep.sh CASE.toml OUT_DIR}
out_dir=${2:?usage: sbatch tools/slurm_sweep.sh CASE.toml OUT_DIR}
stratum=${STRATUM:-$(pwd)/build/release/tools/stratum/stratum}

export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export OMP_PLACES=cores OMP_PROC_BIND=close

# The output directory must be on a filesystem every node sees: each rank writes the outputs of
# the specimens it runs there.
mkdir -p "$out_dir"

# srun starts one stratum per task (Open MPI built with PMIx support; otherwise use
# `mpirun -np "$SLURM_NTASKS" --map-by slot:PE="$OMP_NUM_THREADS"` instead of srun).
# Slurm sends SIGTERM before the time limit: running specimens stop (and write a checkpoint when
# the case enables them), completed ones keep their result files for the resume.
srun --cpu-bind=cores "$stratum" run "$case_file" --out "$out_dir" \
  --threads "$OMP_NUM_THREADS" --resume --quiet
