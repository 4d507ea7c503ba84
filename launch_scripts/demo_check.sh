#!/usr/bin/env bash
# CI check of the demo: runs `launch_scripts/demo.sh --headless` and verifies
# its outputs. Prints one line per check and finally "N passed, N failed";
# exits non-zero when any check failed.
#
#   launch_scripts/demo_check.sh [--no-build] [OUT_DIR]     (default: a temporary folder)
#
# Checks: the demo's verdict; the bag (metadata.yaml, .mcap, `imc_bag info`,
# formation and vehicle topics present); the bag through two independent Python
# readers (tests/python/check_bag.py: rosbags and mcap-ros2-support) when a
# Python with them is available ($IMC_BAG_PYTHON, .venv-bag/ or .venv/; with
# DEMO_CHECK_VENV=1 .venv-bag is created from PyPI when missing); the figures
# (PNG signature, SVG parses as XML); the summary JSON (success, the induced
# fault seen); the logs.
# shellcheck disable=SC2016  # the bash -c scripts expand their own arguments
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
ROOT=$(pwd)

DEMO_ARGS=(--headless)
OUT=""
for arg in "$@"; do
  case "$arg" in
    --no-build) DEMO_ARGS+=(--no-build) ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "demo_check.sh: unknown option $arg" >&2; exit 1 ;;
    *) OUT=$arg ;;
  esac
done
if [ -z "$OUT" ]; then
  OUT=$(mktemp -d "${TMPDIR:-/tmp}/imc-demo-check.XXXXXX")/run
fi

PASS=0
FAIL=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@" >/tmp/demo_check.$$ 2>&1; then
    PASS=$((PASS + 1)); echo "PASS  $name"
  else
    FAIL=$((FAIL + 1)); echo "FAIL  $name"; sed 's/^/      /' /tmp/demo_check.$$ | tail -15
  fi
  rm -f /tmp/demo_check.$$
}
skip() { echo "SKIP  $1"; }

t0=$(date +%s)
echo "== demo.sh ${DEMO_ARGS[*]} $OUT"
launch_scripts/demo.sh "${DEMO_ARGS[@]}" "$OUT"
DEMO_RC=$?
t1=$(date +%s)
echo "== demo took $((t1 - t0)) s; checking $OUT"

BIN=${CARGO_TARGET_DIR:-$ROOT/target}/${DEMO_PROFILE:-release}
check "demo.sh exit status 0" test "$DEMO_RC" = 0
check "bag folder has metadata.yaml and an .mcap file" \
  bash -c 'test -s "$1/bag/metadata.yaml" && ls "$1"/bag/*.mcap >/dev/null' _ "$OUT"
check "imc_bag info reads the bag" "$BIN/imc_bag" info "$OUT/bag"
check "bag holds /formation/status, /formation/events and every vehicle's fix" bash -c '
  info=$("$1" info "$2/bag") || exit 1
  for t in /formation/status /formation/events /lauv_1/fix /lauv_2/fix /lauv_3/fix; do
    echo "$info" | grep -q -- "$t" || { echo "missing $t"; exit 1; }
  done' _ "$BIN/imc_bag" "$OUT"

PY=""
for cand in "${IMC_BAG_PYTHON:-}" "$ROOT/.venv-bag/bin/python" "$ROOT/.venv/bin/python"; do
  if [ -n "$cand" ] && [ -x "$cand" ] && "$cand" -c 'import rosbags, mcap_ros2' 2>/dev/null; then
    PY=$cand; break
  fi
done
if [ -z "$PY" ] && [ "${DEMO_CHECK_VENV:-0}" = 1 ]; then
  echo "== creating .venv-bag (rosbags, mcap-ros2-support from PyPI)"
  python3 -m venv "$ROOT/.venv-bag" && "$ROOT/.venv-bag/bin/pip" install -q rosbags mcap-ros2-support \
    && PY=$ROOT/.venv-bag/bin/python
fi
if [ -n "$PY" ]; then
  check "Python readers (rosbags, mcap-ros2-support) decode the bag" "$PY" tests/python/check_bag.py "$OUT/bag"
else
  skip "Python readers: no Python with rosbags + mcap-ros2-support (set IMC_BAG_PYTHON or DEMO_CHECK_VENV=1)"
fi

check "figures: at least one PNG and one SVG" bash -c 'ls "$1"/figures/*.png && ls "$1"/figures/*.svg' _ "$OUT"
check "figures: every PNG has the PNG signature, every SVG parses" python3 - "$OUT/figures" <<'PY'
import sys, pathlib, xml.etree.ElementTree as ET
d = pathlib.Path(sys.argv[1])
pngs, svgs = sorted(d.glob("*.png")), sorted(d.glob("*.svg"))
assert pngs and svgs, "no figures"
for p in pngs:
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{p.name}: not a PNG"
for s in svgs:
    root = ET.parse(s).getroot()
    assert root.tag.endswith("svg"), f"{s.name}: root is {root.tag}"
print(f"{len(pngs)} PNG, {len(svgs)} SVG ok")
PY
check "summary.json says success" python3 - "$OUT/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print("outcome:", d.get("outcome"), "success:", d.get("success"))
assert d.get("success") is True
PY
check "summary.json shows the induced fault (lauv_2 violation or a wait)" python3 - "$OUT/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
seen = [e for e in d.get("events", []) if e.get("kind") != "phase"
        and ("lauv_2" in e.get("vehicles", []) or e.get("kind", "").startswith("cs"))]
for e in seen[:10]:
    print(e.get("t"), e.get("kind"), e.get("vehicles"), e.get("text"))
assert seen, "no event about lauv_2 or a cooperative strategy"
PY
check "logs of every process are present" bash -c '
  for f in lauv_sim imc_bridge formation_coordinator imc_bag_record team_view; do
    test -s "$1/logs/$f.log" || { echo "missing or empty logs/$f.log"; exit 1; }
  done' _ "$OUT"

echo "== outputs: $OUT (demo $((t1 - t0)) s, total $(( $(date +%s) - t0 )) s)"
echo "$PASS passed, $FAIL failed"
[ "$FAIL" = 0 ]
