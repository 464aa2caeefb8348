#!/usr/bin/env bash
# report.html in a real browser: gisim run writes it into a result folder; headless Chromium opens it
# with a probe injected at the top of <head>, which records console errors and failed loads, then
# counts the cells' table rows and checks every image loaded (naturalWidth > 0). The rows must match
# cells.csv, no error may be logged, and the page must hold the plots. Then again with matplotlib
# hidden: one line says why there are no plots and gisim's own page has the table.
# Skipped (exit 77) where Chromium is missing or cannot start.
# usage: test_report_page.sh GISIM
set -uo pipefail
gisim=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
browser=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
[ -n "$browser" ] || { echo "SKIP: no Chromium (Debian: apt-get install chromium)"; exit 77; }
python=/usr/bin/python3
[ -x "$python" ] || python=$(command -v python3)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
if ! timeout 60 "$browser" --headless --disable-gpu --no-sandbox --dump-dom "data:text/html,<p>up</p>" >probe.out 2>&1 ||
   ! grep -q "<p>up</p>" probe.out; then
  echo "SKIP: $browser cannot start headless here: $(tail -1 probe.out)"; exit 77
fi

# Opens RESULT/report.html with the probe; prints the probe's JSON (from the <pre> the probe adds, not
# from the probe's own source, which the dumped DOM holds too).
open_page() {
  "$python" - "$1/report.html" "$dir/probe.html" <<'PY' || fail "cannot inject the probe into $1/report.html"
import sys
page = open(sys.argv[1]).read()
probe = """<script>
window.__probe = {errors: []};
const original = console.error;
console.error = function (...a) { window.__probe.errors.push("console.error: " + a.join(" ")); original.apply(console, a); };
window.addEventListener("error", e => window.__probe.errors.push("error: " + (e.message || (e.target && (e.target.src || e.target.href)) || "?")), true);
window.addEventListener("load", () => {
  const p = window.__probe;
  p.rows = document.querySelectorAll("#cells tbody tr").length;
  p.images = Array.from(document.images).map(i => ({alt: i.alt, loaded: i.complete && i.naturalWidth > 0}));
  const out = document.createElement("pre");
  out.id = "probe-result";
  out.textContent = "PROBE" + JSON.stringify(p) + "PROBE";
  document.body.appendChild(out);
});
</script>"""
head = page.index("<head>") + len("<head>")
open(sys.argv[2], "w").write(page[:head] + probe + page[head:])
PY
  timeout 120 "$browser" --headless --disable-gpu --no-sandbox --virtual-time-budget=10000 --dump-dom \
    "file://$dir/probe.html" 2>/dev/null | sed -n 's/.*<pre id="probe-result">PROBE\(.*\)PROBE<\/pre>.*/\1/p'
}

# Checks the probe's JSON ($1) against RESULT's cells.csv ($2); $3: the fewest images the page must hold.
check_probe() {
  "$python" - "$1" "$2/cells.csv" "$3" <<'PY'
import csv, json, sys
probe = json.loads(sys.argv[1])
cells = list(csv.DictReader(open(sys.argv[2])))
problems = []
if probe["errors"]:
    problems.append(f"errors in the page: {probe['errors']}")
if probe["rows"] != len(cells):
    problems.append(f"the table has {probe['rows']} rows, cells.csv {len(cells)}")
bad = [i["alt"] for i in probe["images"] if not i["loaded"]]
if bad:
    problems.append(f"images that did not load: {bad}")
if len(probe["images"]) < int(sys.argv[3]):
    problems.append(f"{len(probe['images'])} images, want at least {sys.argv[3]}")
if problems:
    sys.exit("; ".join(problems))
print(f"ok: {probe['rows']} rows = cells.csv, {len(probe['images'])} images loaded, no console error")
PY
}

scenario=$here/scenarios/analytic_point_plane.json
if ! "$python" -c "import matplotlib" 2>/dev/null; then
  echo "SKIP: $python has no matplotlib, so the plotted page cannot be checked (Debian: python3-matplotlib)"; exit 77
fi
env -u GISIM_PLOTS GISIM_PYTHON="$python" "$gisim" run "$scenario" --output run >log 2>&1 || fail "gisim run: $(cat log)"
[ -f run/report.html ] || fail "no run/report.html"
grep -q "no plots" log && fail "gisim drew no plots: $(grep 'no plots' log)"
probe=$(open_page run)
[ -n "$probe" ] || fail "Chromium gave no probe result for run/report.html"
check_probe "$probe" run 3 || fail "run/report.html: see above"
grep -q '<img src="data:image/png;base64,' run/report.html || fail "the images are not inlined as data URIs"
grep -q 'src="http\|src="file:\|href="http' run/report.html && fail "report.html fetches something: it must be self-contained"

# matplotlib hidden: one line says so; gisim's own page still has every cell.
mkdir -p hide/matplotlib
echo 'raise ImportError("hidden by test_report_page.sh")' >hide/matplotlib/__init__.py
env -u GISIM_PLOTS GISIM_PYTHON="$python" PYTHONPATH="$dir/hide" "$gisim" run "$scenario" --output plain >log 2>&1 ||
  fail "gisim run without matplotlib: $(cat log)"
[ "$(grep -c 'no plots' log)" = 1 ] || fail "want one line saying there are no plots, got: $(grep 'no plots' log)"
grep -q "cannot import matplotlib" log || fail "the line does not say matplotlib is missing: $(grep 'no plots' log)"
for f in cells.csv scaling.csv scaling_fits.csv; do [ -f "plain/$f" ] || fail "no plain/$f without matplotlib"; done
[ -e plain/scaling.png ] && fail "a plot without matplotlib?"
grep -q "cells' table only" plain/report.html || fail "gisim's own page does not say it has the table only"
probe=$(open_page plain)
check_probe "$probe" plain 0 || fail "plain/report.html: see above"
echo "ok: without matplotlib one line says so and gisim's own page has the table"
