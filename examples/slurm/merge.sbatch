#!/bin/bash
# Merges the shards of campaign.sbatch's array into $OUT (trials.csv, summary.json; the figures
# with FIGURES=1): byte-identical to the same campaign run on one machine. submit.sh runs it
# after the array (--dependency=afterok); by hand:
#   sbatch --dependency=afterok:ARRAY_JOB_ID merge.sbatch
#SBATCH --job-name=baton-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=baton-merge-%j.out
set -euo pipefail

baton=${BATON:-baton}
out=${OUT:-campaign}
figures=(--no-figures)  # FIGURES=1: draw workspace.png and handover_times.png (gnuplot)
if [ "${FIGURES:-0}" = 1 ]; then figures=(); fi
"$baton" campaign merge "$out"/shards/* --out "$out" "${figures[@]}"
