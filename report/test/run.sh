#!/usr/bin/env bash
# Browser test of the offline HTML report.
#
#   report/test/run.sh [report.html [screenshot.png]]
#
# Without a report: checks that the checked-in bundle matches report/src,
# builds three reports of the Table IV robot with `gough report` (full,
# without the singularity and the MSFS, and over an orientation set) and
# tests them.
# Installs what it needs when missing: the npm packages (npm ci in report/)
# and Debian's chromium (apt-get). The screenshot defaults to
# target/gough-report/screenshot.png (plus screenshot-view.png, the 3D view).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
report_dir="$(dirname "$here")"
root="$(dirname "$report_dir")"

html="${1:-}"
shot="${2:-$root/target/gough-report/screenshot.png}"
mkdir -p "$(dirname "$shot")"

if [ ! -f "$report_dir/node_modules/playwright-core/package.json" ] || [ ! -f "$report_dir/node_modules/pngjs/package.json" ]; then
  echo "== npm ci (report/)"
  (cd "$report_dir" && npm ci --no-audit --no-fund)
fi

if [ ! -x /usr/bin/chromium ] && [ -z "${CHROMIUM:-}" ]; then
  echo "== installing chromium (apt-get)"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >/dev/null
fi

if [ -n "$html" ]; then
  echo "== browser test: $html"
  exec node "$here/browser.mjs" "$html" "$shot"
fi

# No report given: check the checked-in bundle is built from src/, then test
# a full report and one without the optional parts.
echo "== checking assets/viewer.min.js against report/src"
(cd "$report_dir" && node build.mjs --check)
out="$root/target/gough-report"
echo "== building the reports in $out (gough report, Table IV robot)"
# GOUGH_CLI_FEATURES: the features the caller built gough-cli with (CI: mpi), so that this
# build is the same one and not a second link.
(cd "$root" && cargo build --release -p gough-cli ${GOUGH_CLI_FEATURES:+--features "$GOUGH_CLI_FEATURES"})
"$root/target/release/gough" report --eps 6 --quiet -o "$out/gough-report.html"
"$root/target/release/gough" report --eps 6 --quiet --no-singularity --no-msfs -o "$out/gough-report-bare.html"
"$root/target/release/gough" report --eps 6 --quiet --euler-range=-5:5,-5:5,-5:5 -o "$out/gough-report-set.html" 2>/dev/null
echo "== browser test: full report"
node "$here/browser.mjs" "$out/gough-report.html" "$shot"
echo "== browser test: report without singularity and msfs"
node "$here/browser.mjs" "$out/gough-report-bare.html" "$out/screenshot-bare.png"
echo "== browser test: report over an orientation set (total workspace, no MSFS ball)"
node "$here/browser.mjs" "$out/gough-report-set.html" "$out/screenshot-set.png"
