#!/usr/bin/env bash
# renamed_robot.sh BATON WORK MODELS: the benchmark workloads take every link from the robot's
# description, none by name. A copy of the shipped Panda with every link, joint and robot name
# changed (the substitutions of tests/support/renamed_panda.hpp) stands in for models/panda
# (BATON_MODELS_DIR); `baton bench qp-generate` then writes the same instances as on the Panda,
# and `baton bench control` runs its workloads without a failed cycle.
set -euo pipefail
baton=$1 work=$2 models=$3
rm -rf "$work" && mkdir -p "$work/models/panda"
for f in panda.urdf panda_limits.yaml panda_description.yaml; do
  sed -e 's/panda_grasp_centre/gripper_tcp/g' -e 's/panda_hand/gripper_palm/g' \
    -e 's/panda_link/arm_segment/g' -e 's/panda_joint/arm_axis/g' \
    -e 's/name="panda"/name="renamed_arm"/g' -e 's/robot: panda/robot: renamed_arm/g' \
    -e 's/panda/arm/g' -e 's/Panda/Arm/g' "$models/panda/$f" > "$work/models/panda/$f"
  if grep -qi panda "$work/models/panda/$f"; then
    echo "$f: a Panda name is left in the renamed copy"
    exit 1
  fi
done
"$baton" bench qp-generate --count 3 --sequence-count 20 --out "$work/panda" > /dev/null
BATON_MODELS_DIR="$work/models" "$baton" bench qp-generate --count 3 --sequence-count 20 \
  --out "$work/renamed" > /dev/null
for f in "$work"/panda/*.txt.gz; do
  if ! cmp -s <(gzip -dc "$f") <(gzip -dc "$work/renamed/$(basename "$f")"); then
    echo "bench qp-generate: $(basename "$f") differs on the renamed Panda"
    exit 1
  fi
done
BATON_MODELS_DIR="$work/models" "$baton" bench control --cycles 500
