#!/usr/bin/env bash
# figure_inputs.sh BATON WORK: names from input files and the output folder reach gnuplot as
# text, never as commands. A scenario whose name holds backquotes (gnuplot runs `...` inside
# double quotes) and a quote, written into a folder whose name holds a quote (the shell command
# that runs gnuplot), gives its figure and runs nothing. Exit 77 (skipped) without gnuplot.
set -euo pipefail
baton=$1 work=$2
command -v gnuplot > /dev/null || exit 77
rm -rf "$work" && mkdir -p "$work"
cd "$work"
cat > scenario.yaml <<YAML
name: "\`touch $work/ran\` it's"
duration: 2.0
YAML
out="$work/it's out"
# A 2 s trial that ends in its time limit (exit 2): the figure is drawn all the same.
status=0
"$baton" simulate scenario.yaml --out "$out" > log.txt 2>&1 || status=$?
if [ "$status" -ne 2 ]; then
  echo "exit status $status, expected 2:"
  cat log.txt
  exit 1
fi
if [ -e "$work/ran" ]; then
  echo "gnuplot ran a command from the scenario's name"
  exit 1
fi
if [ ! -s "$out/fig8.png" ]; then
  echo "no fig8.png in '$out':"
  cat log.txt
  exit 1
fi
grep -q "it''s" "$out/fig8.gp" || { echo "fig8.gp lacks the quoted title"; exit 1; }
