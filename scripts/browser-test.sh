#!/usr/bin/env bash
# Real-browser test of `replan view` and `replan report` (docs/viewer.md): installs Debian's
# chromium and chromium-driver when absent, builds the CLI (in the profile REPLAN_CARGO_PROFILE names, default release), writes a
# view page and a report page, and drives headless Chromium through chromedriver (Selenium in a
# venv): no console error, the slider moves the robot to the simulator's positions, a screenshot
# is not blank. Screenshots go to $BROWSER_TEST_OUT (default: a temporary folder).
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
  echo "browser-test: installing chromium and chromium-driver (apt-get)"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null
fi
target=${CARGO_TARGET_DIR:-target}
profile=${REPLAN_CARGO_PROFILE:-release}
bin=$target/$([ "$profile" = dev ] && echo debug || echo "$profile")/replan
cargo build --locked -q --profile "$profile" -p replan   # a no-op when it is up to date
venv=$target/browser-venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import selenium, PIL" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q selenium pillow
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out=${BROWSER_TEST_OUT:-$work/shots}
mkdir -p "$out"

steps=0,60,120
"$bin" --quiet view --map 16 --seed 37 --strategy time-based,oracle:horizon=40 \
  --out "$work/ep.html" --json --at-step "$steps" >"$work/view.json"
"$bin" --quiet eval --map 16 --strategy time-based,distance-based,stuck-based --episodes 30 \
  --out "$work/eval" >/dev/null
"$bin" --quiet report "$work/eval" --out "$work/report/report.html" --views 2 \
  --forest-svg "$work/report/forest.svg" >/dev/null
# Bad input: one line, exit 2, nothing written.
mkdir -p "$work/not-results"
for args in "view --map 16 --strategy time-based,no-such-rule --out $work/bad.html" \
  "view --map 16 --rng numpy --seed 9999999999 --strategy time-based --out $work/bad.html" \
  "report $work/not-results --out $work/bad.html"; do
  set +e
  "$bin" --quiet $args 2>"$work/err.txt"
  rc=$?
  set -e
  if [ "$rc" != 2 ] || [ -e "$work/bad.html" ] || [ "$(wc -l <"$work/err.txt")" != 1 ]; then
    echo "browser-test: FAIL: replan $args: exit $rc, $(wc -l <"$work/err.txt") lines" >&2
    exit 1
  fi
done
ls -l "$work/ep.html" "$work/report/report.html" | awk '{print "browser-test: " $5 " bytes " $9}'

"$venv/bin/python" scripts/browser_test.py --view "$work/ep.html" --sim "$work/view.json" \
  --report "$work/report/report.html" --shots "$out"
echo "browser-test: passed in $(( $(date +%s) - t0 )) s (screenshots in $out)"
