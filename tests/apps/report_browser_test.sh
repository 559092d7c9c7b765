#!/usr/bin/env bash
# report_browser_test.sh <waco> <fixture-dir> <work-dir>
# Renders the run report of a committed fixture (results.json + a render) with
# `waco report`, screenshots it in headless Chromium, and checks that the
# screenshot exists and is not blank (pixel statistics, python3 stdlib only).
# Fails with a clear message when Chromium is not installed (scripts/deps.txt).
set -euo pipefail
waco="$1"; fixture="$2"; work="$3"

fail() { echo "report_browser_test: FAIL: $*" >&2; exit 1; }

browser=""
for b in chromium chromium-browser google-chrome; do
  if command -v "$b" >/dev/null 2>&1; then browser="$(command -v "$b")"; break; fi
done
[ -n "$browser" ] || fail "no Chromium found (looked for chromium, chromium-browser, google-chrome); install it: apt-get install -y chromium (listed in scripts/deps.txt)"
command -v python3 >/dev/null 2>&1 || fail "python3 is needed to check the screenshot"

rm -rf "$work"
mkdir -p "$work/run"
cp "$fixture"/* "$work/run/"
"$waco" report "$work/run" || fail "waco report exited with $?"
report="$work/run/report.html"
[ -s "$report" ] || fail "$report was not written"
grep -q '<svg' "$report" || fail "$report has no SVG plot"
if grep -Eq '(src|href)="https?:' "$report"; then fail "$report refers to external assets"; fi
echo "report: $report ($(wc -c <"$report") bytes)"

shot="$work/report.png"
rm -f "$shot"
timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --hide-scrollbars \
  --no-first-run --user-data-dir="$work/profile" --screenshot="$shot" --window-size=1280,2000 \
  "file://$(cd "$(dirname "$report")" && pwd)/report.html" >"$work/chromium.log" 2>&1 ||
  { tail -20 "$work/chromium.log" >&2; fail "$browser did not finish the screenshot"; }
[ -s "$shot" ] || { tail -20 "$work/chromium.log" >&2; fail "no screenshot written ($shot)"; }

python3 - "$shot" <<'EOF'
import struct, sys, zlib
path = sys.argv[1]
data = open(path, 'rb').read()
if data[:8] != b'\x89PNG\r\n\x1a\n':
    sys.exit(f"{path}: not a PNG")
pos, idat = 8, []
w = h = depth = ctype = interlace = None
while pos < len(data):
    n, kind = struct.unpack('>I4s', data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b'IHDR':
        w, h, depth, ctype, _, _, interlace = struct.unpack('>IIBBBBB', body)
    elif kind == b'IDAT':
        idat.append(body)
    pos += 12 + n
if w is None or depth != 8 or ctype not in (2, 6) or interlace:
    sys.exit(f"{path}: unexpected PNG format (depth {depth}, colour type {ctype}, interlace {interlace})")
bpp = 3 if ctype == 2 else 4
raw = zlib.decompress(b''.join(idat))
stride = w * bpp
prev = bytearray(stride)
rows = []
for y in range(h):
    f = raw[y * (stride + 1)]
    line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    if f == 1:
        for i in range(bpp, stride): line[i] = (line[i] + line[i - bpp]) & 255
    elif f == 2:
        line = bytearray((a + b) & 255 for a, b in zip(line, prev))
    elif f == 3:
        for i in range(stride): line[i] = (line[i] + ((line[i - bpp] if i >= bpp else 0) + prev[i]) // 2) & 255
    elif f == 4:
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0; b = prev[i]; c = prev[i - bpp] if i >= bpp else 0
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(line)
    prev = line
# Statistics on a 4-pixel grid.
lum, coloured, hist = [], 0, {}
for y in range(0, h, 4):
    line = rows[y]
    for x in range(0, w, 4):
        r, g, b = line[x * bpp], line[x * bpp + 1], line[x * bpp + 2]
        lum.append(0.299 * r + 0.587 * g + 0.114 * b)
        coloured += max(r, g, b) - min(r, g, b) > 60
        key = (r >> 3, g >> 3, b >> 3)
        hist[key] = hist.get(key, 0) + 1
n = len(lum)
mean = sum(lum) / n
std = (sum((v - mean) ** 2 for v in lum) / n) ** 0.5
background = max(hist.values()) / n
print(f"screenshot {path}: {w}x{h}, luminance mean {mean:.1f} std {std:.1f}, "
      f"background {100 * background:.1f}%, coloured {100 * coloured / n:.2f}%, {len(hist)} colours")
problems = []
if (w, h) != (1280, 2000): problems.append(f"size {w}x{h}, wanted 1280x2000")
if std < 8: problems.append("nearly uniform luminance (blank page?)")
if background > 0.97: problems.append("more than 97% of the page is one colour")
if coloured / n < 0.002: problems.append("no coloured plot marks or badges")
if len(hist) < 40: problems.append("too few distinct colours for a report with plots")
if problems: sys.exit("report_browser_test: FAIL: screenshot looks blank: " + "; ".join(problems))
EOF
echo "report_browser_test: ok ($shot)"
