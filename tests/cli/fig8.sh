#!/usr/bin/env bash
# fig8.sh BATON DIR MODELS: the Fig. 8 figure of `baton simulate` (apps/baton/simulate_command.cpp
# writes fig8.gp for the recorded trial.csv and runs gnuplot). Runs a successful and a failing
# shipped scenario with the figures on, then checks each fig8.png: a PNG of the script's
# 1400x860 that ffmpeg decodes, with each of the four curves' colours drawn; and, gnuplot's SVG
# terminal on the same fig8.gp, its text: the axis labels, the four key entries, the title with
# the outcome, and a label for every phase the trial's summary.json lists. Exit 77 (skipped)
# without gnuplot, ffmpeg or python3.
set -uo pipefail
baton=$1 dir=$2 models=$3
for tool in gnuplot ffmpeg ffprobe python3; do
  command -v "$tool" >/dev/null 2>&1 || { echo "$tool not found: skipped"; exit 77; }
done
rm -rf "$dir" && mkdir -p "$dir" && cd "$dir" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

check() {  # check NAME SCENARIO STATUS OUTCOME
  local name=$1 scenario=$2 want=$3 outcome=$4 out="$dir/$1"
  "$baton" simulate "$models/scenarios/$scenario" --out "$out" >"$dir/$name.log" 2>&1
  local status=$?
  [ "$status" -eq "$want" ] || fail "$name: baton simulate exited $status, expected $want: $(cat "$dir/$name.log")"
  grep -q "wrote $out/fig8.png" "$dir/$name.log" || fail "$name: no 'wrote .../fig8.png' in $dir/$name.log"
  [ -s "$out/fig8.png" ] || fail "$name: $out/fig8.png is missing or empty"
  [ "$(head -c 8 "$out/fig8.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] ||
    fail "$name: fig8.png has no PNG signature"
  local info
  info=$(ffprobe -v error -select_streams v:0 -show_entries stream=codec_name,width,height \
    -of csv=p=0 "$out/fig8.png") || fail "$name: ffprobe cannot read fig8.png"
  [ "$info" = "png,1400,860" ] || fail "$name: fig8.png is '$info', expected png,1400,860"
  ffmpeg -v error -y -i "$out/fig8.png" -f rawvideo -pix_fmt rgb24 "$out/fig8.rgb" ||
    fail "$name: ffmpeg cannot decode fig8.png"
  # Each curve's colour (fig8.gp's line colours) on at least 300 pixels.
  python3 - "$out/fig8.rgb" <<'EOF' || fail "$name: a curve is missing from fig8.png"
import sys
data = open(sys.argv[1], "rb").read()
assert len(data) == 1400 * 860 * 3, len(data)
curves = {"hand-object distance": (0x1f, 0x77, 0xb4), "base-object distance": (0x2c, 0xa0, 0x2c),
          "true contact force": (0xd6, 0x27, 0x28), "seen contact force": (0x94, 0x67, 0xbd)}
counts = dict.fromkeys(curves, 0)
for i in range(0, len(data), 3):
    r, g, b = data[i], data[i + 1], data[i + 2]
    for name, (cr, cg, cb) in curves.items():
        if abs(r - cr) + abs(g - cg) + abs(b - cb) < 24:
            counts[name] += 1
print("   curve pixels:", counts)
missing = [n for n, c in counts.items() if c < 300]
if missing:
    print("   too few pixels of:", ", ".join(missing))
    sys.exit(1)
EOF
  # The same script to SVG: its text.
  sed -e "s/^set terminal .*/set terminal svg size 1400,860 font 'Sans,11'/" \
    -e "s/^set output .*/set output 'fig8.svg'/" "$out/fig8.gp" >"$out/fig8_svg.gp"
  (cd "$out" && gnuplot fig8_svg.gp) || fail "$name: gnuplot failed on fig8_svg.gp"
  python3 - "$out/fig8.svg" "$out/summary.json" "$outcome" <<'EOF' || fail "$name: a label is missing from fig8"
import html, json, re, sys
svg = open(sys.argv[1]).read()
texts = [html.unescape(re.sub(r"<[^>]+>", "", t)) for t in re.findall(r"<text[^>]*>(.*?)</text>", svg, re.S)]
summary = json.load(open(sys.argv[2]))
wanted = ["time [s]", "distance [m]", "contact force [N]",
          "robot's hand (tool frame) to object [m]", "robot base to object [m]",
          "contact force, true [N]", "contact force the controller sees [N]",
          summary["scenario"] + ": " + sys.argv[3]]
wanted += sorted({"idle"} | {t["to"] for t in summary["transitions"]})
missing = [w for w in wanted if not any(w in t for t in texts)]
print("   labels:", len(wanted), "checked,", len(texts), "texts in the SVG")
if missing:
    print("   missing:", missing)
    sys.exit(1)
EOF
  echo "$name: fig8.png and its labels OK"
}

check success giver_default.yaml 0 "success"
check failure giver_hold_forever.yaml 2 "failure"
