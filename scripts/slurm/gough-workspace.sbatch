#!/bin/bash
# A workspace paving across K nodes with MPI (cargo feature `mpi` of gough-cli).
#
#   sbatch --nodes=4 scripts/slurm/gough-workspace.sbatch            # K = 4 nodes
#   sbatch --nodes=2 --export=ALL,EPS=0.5 scripts/slurm/gough-workspace.sbatch
#
# One rank per node, each with all the cores of its node (its thread pool); rank 0 runs the
# paver and writes the result, the other ranks separate the boxes it hands them. The result
# is the file a single-process run writes (boxes, order, counts, volumes), whatever K.
# Submit from the repository root (Slurm starts the job there); the build needs an MPI
# library and libclang on the login node (e.g. `module load openmpi llvm`, site-dependent).
#SBATCH --job-name=gough-workspace
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
#SBATCH --time=01:00:00
#SBATCH --output=gough-workspace-%j.log

set -euo pipefail

EPS=${EPS:-1}
REGION=${REGION:--150:150,-150:150,400:560}
ROBOT=${ROBOT:-robots/table4.toml}
# Where the result goes: one JSON file (a serialised Paving), written by rank 0 under a
# temporary name and renamed when the run is complete.
OUT=${OUT:-results/workspace-$SLURM_JOB_ID.json}
mkdir -p "$(dirname "$OUT")"

# Build once, on the first node, with the feature (the binary must be visible to all nodes:
# a shared file system).
cargo build --release -p gough-cli --features mpi

# Every rank gets all the CPUs of its node for its threads (--threads 0: all cores).
srun --ntasks-per-node=1 --cpus-per-task="${SLURM_CPUS_ON_NODE:-1}" --cpu-bind=none \
    target/release/gough workspace --robot "$ROBOT" --region="$REGION" --eps "$EPS" \
    --quiet -o "$OUT"
# The exit code is gough's (0 converged, 3 a budget left pending boxes); a rank that died
# ends the job with a non-zero code and no file at $OUT.
echo "result: $OUT"
