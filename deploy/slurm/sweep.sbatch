#!/bin/bash
# A c40emu sweep as a Slurm job array: each array task runs one shard of the grid
# (`--shard auto` reads SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT / SLURM_ARRAY_TASK_MIN),
# on the CPUs Slurm gave it. When all tasks are done, merge the shards into the bytes the
# unsharded sweep would have written:
#
#   jid=$(sbatch --parsable deploy/slurm/sweep.sbatch)
#   sbatch --dependency=afterok:$jid --wrap 'c40emu sweep merge sweep-out/shard-* --out sweep-out/merged'
#
# Settings (environment, e.g. `sbatch --export=ALL,SWEEP_SPEC=my.toml …`):
#   SWEEP_SPEC  the sweep file (default sweep.toml)
#   SWEEP_OUT   where the shard directories go (default sweep-out)
#   C40EMU      the c40emu binary (default: c40emu on PATH)
# A task that is re-run (requeued, or resubmitted with the same array) resumes its shard.
#SBATCH --job-name=c40emu-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=c40emu-sweep-%A_%a.log
set -euo pipefail
"${C40EMU:-c40emu}" sweep "${SWEEP_SPEC:-sweep.toml}" --shard auto --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --no-progress --out "${SWEEP_OUT:-sweep-out}/shard-${SLURM_ARRAY_TASK_ID}"
