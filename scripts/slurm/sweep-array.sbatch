#!/bin/bash
# A Slurm array that runs one experiment as N shards, then a merge step.
#
# Submit (from the repository root, on a shared file system; build first with
# `cargo build --release -p replan`):
#
#   jid=$(sbatch --parsable --array=1-8 scripts/slurm/sweep-array.sbatch run experiments/paper/table2.toml runs/table2)
#   sbatch --dependency=afterok:$jid --array=1 scripts/slurm/sweep-array.sbatch merge experiments/paper/table2.toml runs/table2
#
# Each array task runs `replan sweep` with the shard taken from SLURM_ARRAY_TASK_ID and
# SLURM_ARRAY_TASK_COUNT (shard K of N; counted from SLURM_ARRAY_TASK_MIN, so --array=0-7 works
# too). A task owns the jobs with index % N == K-1, and every evaluation of a model trained in
# the sweep runs in the shard of its training, so tasks never wait for each other and never
# repeat work. Job folders appear atomically with a done marker, so a failed or preempted task
# can simply be resubmitted: it runs only its jobs that are not done. Seeds never depend on the
# shard, so the merged table is byte-identical to an unsharded run. Without a shared file
# system, copy every task's OUT/jobs/* into one OUT/ (with its experiment.toml) and merge there.
#
#SBATCH --job-name=replan-sweep
#SBATCH --array=1-8
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=04:00:00
#SBATCH --output=replan-sweep-%A_%a.out
set -euo pipefail
mode="${1:?usage: sweep-array.sbatch run|merge EXPERIMENT OUT [SWEEP FLAGS...]}"
experiment="${2:?experiment TOML}"
out="${3:?output folder}"
replan="${REPLAN_BIN:-target/release/replan}"
case "$mode" in
  run)
    # --threads: episodes and training envs on this task's cores only.
    # Arguments after OUT go to `replan sweep` (e.g. --jobs 1, --cache-only).
    "$replan" --quiet --threads "${SLURM_CPUS_PER_TASK:-1}" sweep --experiment "$experiment" --out "$out" "${@:4}"
    ;;
  merge)
    "$replan" table "$out" >"$out/table.md"
    "$replan" table "$out" --format tex >"$out/table.tex"
    cat "$out/table.md"
    ;;
  *)
    echo "sweep-array.sbatch: mode must be run or merge, got $mode" >&2
    exit 2
    ;;
esac
