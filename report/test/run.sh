#!/usr/bin/env bash
# Browser test of the offline HTML report.
#
#   report/test/run.sh [report.html [screenshot.png]]
#
# Without a report: checks that the checked-in bundle matches report/src,
# builds the sample reports (examples/sample_report.rs, full and --bare) and
# tests both.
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
# the full sample and one without the optional parts.
echo "== checking assets/viewer.min.js against report/src"
(cd "$report_dir" && node build.mjs --check)
out="$root/target/gough-report"
echo "== building the sample reports in $out"
(cd "$root" && cargo build --release -p gough-report --example sample_report)
"$root/target/release/examples/sample_report" "$out/sample-report.html"
"$root/target/release/examples/sample_report" "$out/sample-report-bare.html" --bare
echo "== browser test: sample report"
node "$here/browser.mjs" "$out/sample-report.html" "$shot"
echo "== browser test: sample report without singularity, msfs and slices"
node "$here/browser.mjs" "$out/sample-report-bare.html" "$out/screenshot-bare.png"
echo "== browser test: a real report (gough report on the Table IV robot)"
(cd "$root" && cargo build --release -p gough-cli)
"$root/target/release/gough" report --eps 6 --quiet -o "$out/gough-report.html"
node "$here/browser.mjs" "$out/gough-report.html" "$out/screenshot-gough.png"
