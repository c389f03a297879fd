#!/usr/bin/env bash
# Opens a `cellproj regress` report in headless Chromium and checks that
# every image it shows decoded: the report's script writes the counts into
# <body data-images data-loaded> once the page has loaded.
# usage: report_loads.sh REPORT.html
set -euo pipefail
report=$(realpath "$1")
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "report_loads: no chromium (./bootstrap.sh installs it)" >&2; exit 1; }
# --no-sandbox: CI runs as root, where Chromium's sandbox refuses to start.
dom=$("$browser" --headless --no-sandbox --disable-gpu --virtual-time-budget=10000 --dump-dom "file://$report" 2>/dev/null)
body=$(grep -o '<body[^>]*>' <<<"$dom" | head -1)
images=$(sed -n 's/.*data-images="\([0-9]*\)".*/\1/p' <<<"$body")
loaded=$(sed -n 's/.*data-loaded="\([0-9]*\)".*/\1/p' <<<"$body")
echo "report_loads: $report: ${images:-?} images, ${loaded:-?} decoded"
[ -n "$images" ] && [ -n "$loaded" ] && [ "$images" -gt 0 ] && [ "$images" = "$loaded" ]
