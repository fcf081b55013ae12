#!/bin/bash
# submit.sh [TASKS]: submits campaign.sbatch as an array of TASKS shards (default 8) and
# merge.sbatch to run once all of them have succeeded. The environment sets the campaign (see
# campaign.sbatch), e.g.  PROTOCOL=workspace N=100000 OUT=$HOME/ws100k ./submit.sh 32
set -euo pipefail
cd "$(dirname "$0")"
tasks=${1:-8}
array=$(sbatch --parsable --array=1-"$tasks" campaign.sbatch)
merge=$(sbatch --parsable --dependency=afterok:"${array%%;*}" merge.sbatch)
echo "campaign array job $array ($tasks shards), merge job $merge"
