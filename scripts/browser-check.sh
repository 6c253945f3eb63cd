#!/usr/bin/env bash
# Browser check of the study reports: runs every shipped study (studies/*.json) into a
# temporary folder with the release binary and opens each report.html in headless Chromium.
# Each page is opened at a desktop width (1280 px) and at a phone's (420 px). A page fails when
#   - the browser logs a console message (an error, an uncaught exception; the reports carry
#     no scripts, so any message is a fault),
#   - an SVG chart is blank (no drawn data shape with a non-empty box) or has no size,
#   - the content is wider than the page (document scrollWidth > window width),
#   - at the desktop width, a table is wider than its box (it would scroll sideways; at the
#     phone's width a wide table scrolls in its own box, which is how it is meant to be read),
#   - the screenshot is blank (almost every pixel the same colour).
# The layout is read by a small script added to a *copy* of each page (the report itself
# stays script-free; <details> are opened first), whose result the browser writes into the
# DOM it dumps (--dump-dom); the same run takes the screenshot and logs the console to stderr.
# Before the reports it checks itself on deliberately broken pages (a console error, a blank
# SVG, a table wider than the page, a blank page) and fails unless each is caught.
#
# The NSGA-II studies run with at most BROWSER_CHECK_GENERATIONS generations (default 2) of
# at most BROWSER_CHECK_POPULATION designs (default 16) to keep the check short (≈ 45 s);
# their reports are rendered by the same code.
#
# Installs Debian's chromium (and python3) with apt-get when missing (needs root then).
# Environment: PUSHROD (default ${CARGO_TARGET_DIR:-target}/release/pushrod, built when
# missing), CHROMIUM (default: chromium on the PATH), BROWSER_CHECK_KEEP=1 keeps the
# temporary folder (with the screenshots, shots/*.png), BROWSER_CHECK_WIDTHS (default
# "1280 420": the first is the desktop width, the others narrower ones).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
# shellcheck source=scripts/lib.sh
source scripts/lib.sh
script_init browser-check

# --- packages ----------------------------------------------------------------------------
CHROMIUM=${CHROMIUM:-chromium}
missing=()
command -v "$CHROMIUM" > /dev/null 2>&1 || missing+=(chromium)
command -v python3 > /dev/null 2>&1 || missing+=(python3)
if ((${#missing[@]})); then
    apt_install "${missing[@]}"
    command -v "$CHROMIUM" > /dev/null 2>&1 || die "'$CHROMIUM' missing after installing chromium"
fi

# --- pushrod -----------------------------------------------------------------------------
pushrod_binary

T=$(mktemp -d /tmp/browser-check.XXXXXX)
cleanup() {
    if [[ ${BROWSER_CHECK_KEEP:-0} == 1 ]]; then
        echo "[browser-check] kept $T" >&2
    else
        rm -rf "$T"
    fi
}
trap cleanup EXIT

# --- the shipped studies -----------------------------------------------------------------
cp -r "$ROOT/studies" "$T/studies"
python3 - "$T/studies" "${BROWSER_CHECK_GENERATIONS:-2}" "${BROWSER_CHECK_POPULATION:-16}" << 'PY'
import json, pathlib, sys
folder, generations, population = pathlib.Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
for path in sorted(folder.glob("*.json")):
    spec = json.loads(path.read_text())
    search = spec.get("search") or {}
    if search.get("method") == "nsga2":
        search["generations"] = min(search.get("generations", generations), generations)
        search["population"] = min(search.get("population", population), population)
        path.write_text(json.dumps(spec))
PY
pages=()
for spec in "$T"/studies/*.json; do
    name=$(basename "$spec" .json)
    "$PUSHROD" run "$spec" --out "$T/out/$name" --quiet --threads 2 > "$T/$name.log" 2>&1 ||
        die "pushrod run studies/$name.json failed: $(tail -n 5 "$T/$name.log")"
    [[ -f $T/out/$name/report.html ]] || die "studies/$name.json wrote no report.html"
    pages+=("$T/out/$name/report.html")
done
log "ran ${#pages[@]} studies"

# --- deliberately broken pages -----------------------------------------------------------
mkdir -p "$T/broken"
chart='<svg xmlns="http://www.w3.org/2000/svg" class="chart" width="300" height="200"><rect width="100%" height="100%" fill="white"/>'
good="<!DOCTYPE html><html><body><h1>good</h1>$chart<path d=\"M10,10L200,150\" stroke=\"black\"/></svg></body></html>"
printf '%s' "$good" > "$T/broken/good.html"
printf '%s' "${good/<h1>good<\/h1>/<script>console.error(\"boom\")</script>}" > "$T/broken/console.html"
printf '%s' "${good/<path d=\"M10,10L200,150\" stroke=\"black\"\/>/<text x=\"5\" y=\"20\">no data</text>}" > "$T/broken/blank_svg.html"
printf '%s' "${good/<h1>good<\/h1>/<table style=\"width:3000px\"><tr><td>wide<\/td><\/tr><\/table>}" > "$T/broken/wide.html"
printf '%s' "${good/<h1>good<\/h1>/<div class=\"table\" style=\"overflow-x:auto\"><table style=\"width:3000px\"><tr><td>wide<\/td><\/tr><\/table><\/div>}" > "$T/broken/wide_table.html"
printf '%s' '<!DOCTYPE html><html><body></body></html>' > "$T/broken/blank_page.html"
printf '%s' "${good/<h1>good<\/h1>/<div style=\"width:1000px\">wide on a phone<\/div>}" > "$T/broken/wide_on_phone.html"

# --- the check ---------------------------------------------------------------------------
python3 - "$CHROMIUM" "$T" "${BROWSER_CHECK_WIDTHS:-1280 420}" "${pages[@]}" << 'PY'
import concurrent.futures, json, pathlib, struct, subprocess, sys, tempfile, zlib

chromium, tmp, pages = sys.argv[1], pathlib.Path(sys.argv[2]), sys.argv[4:]
widths = [int(w) for w in sys.argv[3].split()]
shots = tmp / "shots"
shots.mkdir(exist_ok=True)

# Added to a copy of each page: open every <details>, then measure.
PROBE = """<script>(function () {
  document.querySelectorAll('details').forEach(function (d) { d.open = true; });
  var outer = Array.prototype.filter.call(document.querySelectorAll('svg'),
      function (s) { return !(s.parentElement && s.parentElement.closest('svg')); });
  var blank = [];
  outer.forEach(function (s, i) {
    var box = s.getBoundingClientRect();
    var drawn = Array.prototype.filter.call(s.querySelectorAll('path,circle,polyline,polygon'),
        function (e) { var b = e.getBBox(); return b.width > 0 || b.height > 0; });
    if (box.width < 10 || box.height < 10 || drawn.length === 0) {
      var t = s.querySelector('text.title');
      blank.push(i + ': ' + (t ? t.textContent : '(untitled)'));
    }
  });
  var scrolled = Array.prototype.filter.call(document.querySelectorAll('div.table'),
      function (d) { return d.scrollWidth > d.clientWidth + 1; }).length;
  var r = {scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth,
           svgs: outer.length, blank: blank, scrolled: scrolled};
  var pre = document.createElement('pre');
  pre.id = 'browser-check-result';
  pre.style.display = 'none';
  pre.textContent = JSON.stringify(r);
  document.body.appendChild(pre);
})();</script>"""


def ink(path):
    """Fraction of image rows that are not one colour. Read from the PNG's filtered
    scanlines (zlib only): a row of one colour is, under every PNG filter, one repeated byte
    after its first pixel, so a blank image has no such rows."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat = 8, b""
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour in (2, 6), f"{path}: unexpected PNG format"
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * bpp + 1
    varied = sum(1 for y in range(h)
                 if len(set(raw[y * stride + 1 + bpp:(y + 1) * stride])) > 1)
    return varied / h


def check(page, label, width=widths[0]):
    """The problems of one page at one window width (empty: it passes)."""
    page = pathlib.Path(page)
    html = page.read_text()
    probe_page = page.with_name(f"{page.stem}.browser-check-{width}.html")
    probe_page.write_text(html.replace("</body>", PROBE + "</body>") if "</body>" in html
                          else html + PROBE)
    shot = shots / (label + ".png")
    with tempfile.TemporaryDirectory() as profile:
        run = subprocess.run(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--disable-extensions", f"--user-data-dir={profile}",
             "--enable-logging=stderr", "--v=0", "--hide-scrollbars",
             f"--window-size={width},2000", f"--screenshot={shot}", "--dump-dom",
             probe_page.as_uri()],
            capture_output=True, text=True, timeout=60)
    probe_page.unlink()
    problems = []
    if run.returncode != 0:
        problems.append(f"chromium exited {run.returncode}: {run.stderr[-500:]}")
    problems += [f"console: {line.split('CONSOLE', 1)[1]}" for line in run.stderr.splitlines()
                 if ":CONSOLE" in line]
    dom = run.stdout
    start = dom.find('id="browser-check-result"')
    if start < 0:
        problems.append("the layout probe did not run (no result in the DOM)")
    else:
        text = dom[dom.index(">", start) + 1:dom.index("</pre>", start)]
        r = json.loads(text.replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">")
                       .replace("&amp;", "&"))
        if r["scrollWidth"] > r["innerWidth"]:
            problems.append(f"content {r['scrollWidth']} px wide in a {r['innerWidth']} px page")
        if r["scrolled"] and width == widths[0]:
            problems.append(f"{r['scrolled']} tables wider than the page (they scroll)")
        problems += [f"blank SVG {b}" for b in r["blank"]]
        if r["svgs"] == 0 and "<svg" in html:
            problems.append("SVGs in the file but none in the page")
    if not shot.is_file():
        problems.append("no screenshot")
    elif ink(shot) < 0.001:
        problems.append("the screenshot is blank")
    return problems


failed = False
# Two pages at a time (each check is one Chromium process).
pool = concurrent.futures.ThreadPoolExecutor(max_workers=2)
# The check must catch every broken page and pass the good one (a page 1000 px wide is
# good on the desktop and too wide on a phone).
expect = [("good", widths[0], None), ("console", widths[0], "console"),
          ("blank_svg", widths[0], "blank SVG"), ("wide", widths[0], "wide"),
          ("wide_table", widths[0], "tables wider"), ("blank_page", widths[0], "blank"),
          ("wide_on_phone", widths[0], None)]
if len(widths) > 1:
    expect.append(("wide_on_phone", widths[-1], "wide"))
results = pool.map(lambda e: check(tmp / "broken" / f"{e[0]}.html", f"broken-{e[0]}-{e[1]}",
                                   e[1]), expect)
for (name, width, word), problems in zip(expect, results):
    if word is None and problems:
        print(f"[browser-check] FAIL self-test: {name}.html at {width} px fails: {problems}",
              file=sys.stderr)
        failed = True
    elif word is not None and not any(word in p for p in problems):
        print(f"[browser-check] FAIL self-test: {name}.html at {width} px not caught "
              f"({problems})", file=sys.stderr)
        failed = True
if failed:
    sys.exit(1)
caught = sum(1 for e in expect if e[2] is not None)
print(f"[browser-check] self-test: {caught} broken pages caught, the good ones pass")
runs = [(page, pathlib.Path(page).parent.name, width) for page in pages for width in widths]
results = pool.map(lambda r: check(r[0], f"{r[1]}-{r[2]}", r[2]), runs)
for (_, name, width), problems in zip(runs, results):
    if problems:
        failed = True
        for p in problems:
            print(f"[browser-check] FAIL {name}/report.html at {width} px: {p}", file=sys.stderr)
    else:
        print(f"[browser-check] ok   {name}/report.html at {width} px")
sys.exit(1 if failed else 0)
PY
log "all reports pass"
