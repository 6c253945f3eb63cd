#!/bin/bash
# Run a pushrod study as a Slurm job array: one shard per array task, then one dependent
# merge job. Run from the project folder on a file system that every node sees.
#
#   N=8
#   JOBID=$(sbatch --parsable --array=0-$((N-1)) \
#       --export=ALL,SPEC=studies/my_study.json,OUT=results/my_study,SHARDS=$N \
#       studies/slurm/run_array.sbatch)
#   sbatch --dependency=afterok:$JOBID \
#       --export=ALL,MERGE=1,OUT=results/my_study studies/slurm/run_array.sbatch
#
# Each array task runs `pushrod run SPEC --out OUT --shard TASK/N`, writing only
# OUT/shards/shard-TASK-of-N.jsonl (+ .json when complete); a requeued or resubmitted task
# resumes its shard, or does nothing if the shard is already complete. The merge job checks
# that every shard is complete and writes OUT/evaluations.csv, report.json and run.json
# (FORCE=1 passes --force to `pushrod merge`). PUSHROD overrides the binary.
#
# CPUs: each task asks for 1 CPU by default, so it fits on any node, and runs that many
# worker threads (--threads $SLURM_CPUS_PER_TASK). Ask for more on the sbatch command line,
# which takes precedence over the #SBATCH lines below, e.g.
#   sbatch --cpus-per-task=8 --parsable --array=... studies/slurm/run_array.sbatch
# A request larger than any node of the partition leaves the tasks pending for ever
# (squeue reason PartitionConfig). --time can be overridden the same way.
#SBATCH --job-name=pushrod-study
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

PUSHROD=${PUSHROD:-target/release/pushrod}
: "${OUT:?set OUT, the output folder shared by the shards}"

if [[ "${MERGE:-0}" == 1 ]]; then
    FORCE_ARG=()
    if [[ "${FORCE:-0}" == 1 ]]; then
        FORCE_ARG=(--force)
    fi
    exec "$PUSHROD" merge "${FORCE_ARG[@]}" "$OUT"
fi

: "${SPEC:?set SPEC, the study spec}"
: "${SHARDS:?set SHARDS, the number of array tasks}"
: "${SLURM_ARRAY_TASK_ID:?submit with --array=0-$((SHARDS - 1))}"
TASK=$SLURM_ARRAY_TASK_ID
SHARD="$OUT/shards/shard-$TASK-of-$SHARDS"
if [[ -e "$SHARD.json" ]]; then
    # A requeued or resubmitted task whose shard already finished: nothing to do
    # (`pushrod run --resume` refuses a finished run).
    echo "pushrod: $SHARD.json: shard $TASK/$SHARDS is already complete"
    exit 0
fi
RESUME=()
if [[ -e "$SHARD.jsonl" ]]; then
    RESUME=(--resume)
fi
exec "$PUSHROD" run "$SPEC" --out "$OUT" --shard "$TASK/$SHARDS" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet "${RESUME[@]}"
