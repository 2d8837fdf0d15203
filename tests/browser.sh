#!/bin/sh
# browser.sh - open the HTML pages of an output tree in headless Chromium
# and check them as a reader would see them:
#
#   sh tests/browser.sh OUTDIR [SHOTDIR]
#
# For OUTDIR/index.html and every OUTDIR/<name>/index.html: no console
# message (an error, a failed load, an uncaught exception), every <img>
# loaded (naturalWidth > 0), every link inside the output tree resolves
# (a file:// read of it succeeds), no link leaves the tree (http:, ...),
# and every number carrying its source (data-src) equals the value in
# the HDF5 file it names, read with bfq, to the 4 digits shown.  With
# SHOTDIR, screenshots SHOTDIR/screenshot_cohort.png and
# SHOTDIR/screenshot_<first session>.png.  Prints one line per problem and
# "browser: N pages, N images, N links, N numbers checked"; exit 1 on any
# problem.  Chromium runs headless as root (--no-sandbox), with a fresh
# profile, no network use and file access between pages (the check page
# reads the pages through an iframe).  Needs Debian's chromium.
set -u
[ $# -ge 1 ] || { echo "usage: sh tests/browser.sh OUTDIR [SHOTDIR]" >&2; exit 64; }
OUTD=$(cd "$1" && pwd) || exit 66
SHOT=${2:-}
BFQ=${BF_BIN:-build/bin}/bfq
CHROME=$(command -v chromium || command -v chromium-browser) ||
    { echo "browser: chromium is not installed (Debian's chromium; tests/deps.sh --test installs it)" >&2; exit 1; }
W=$(mktemp -d "${TMPDIR:-/tmp}/bf-browser.XXXXXX") || exit 73
CK=$OUTD/.check.$$
mkdir -p "$CK" || exit 73
cleanup() { [ -n "${BF_BROWSER_KEEP:-}" ] && cp "$W/res.txt" "$W/console.txt" "$BF_BROWSER_KEEP/" 2>/dev/null; rm -rf -- "$W" "$CK"; }
trap cleanup EXIT
# fileurl PATH: file:// URL of an absolute path, every byte but the
# unreserved ones and '/' percent-encoded (a path may hold spaces,
# quotes, '#', '?', '%' or '\', which a URL would read otherwise)
fileurl() {
    printf 'file://'
    printf '%s' "$1" | od -An -v -tx1 | tr -s ' \n' '\n\n' | grep . |
        LC_ALL=C awk 'BEGIN { hex = "0123456789abcdef" }
             { n = (index(hex, substr($1, 1, 1)) - 1) * 16 + index(hex, substr($1, 2, 1)) - 1
               c = sprintf("%c", n)
               if (c ~ /[A-Za-z0-9._~\/-]/) printf "%s", c; else printf "%%%s", toupper($1) }'
}
chrome() {
    prof=$1; shift
    "$CHROME" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
        --disable-background-networking --disable-component-update --disable-sync \
        --disable-extensions --user-data-dir="$W/profile.$prof" --allow-file-access-from-files \
        --enable-logging=stderr --v=0 "$@"
}
# the pages: names that obey the session-name rule only (no value of the
# tree is spliced into the check page but such names)
pages="index.html"
for d in "$OUTD"/*/; do
    n=$(basename "$d")
    printf '%s\n' "$n" | grep -q -E '^[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}$' || continue
    [ -f "$d/index.html" ] && pages="$pages $n/index.html"
done
{
    echo '<!DOCTYPE html><html><head><meta charset="utf-8"><title>check</title></head><body><pre id="out"></pre><script>'
    printf 'var pages = ['; for p in $pages; do printf '"../%s",' "$p"; done; echo '];'
    cat <<'JS'
var out = [], left = pages.length;
function say(s) { out.push(s); }
function done() { if (--left === 0) { document.getElementById('out').textContent = out.join('\n') + '\nEND\n'; } }
function check(url) {
  var f = document.createElement('iframe');
  f.style.width = '1200px'; f.style.height = '900px';
  f.onload = function () {
    var d = f.contentDocument, base = f.contentWindow.location.href;
    if (!d) { say('PAGE\t' + url + '\tunreadable'); done(); return; }
    say('PAGE\t' + url + '\tok');
    var imgs = d.images;
    for (var i = 0; i < imgs.length; i++) {
      var im = imgs[i];
      say((im.complete && im.naturalWidth > 0 ? 'IMG\tok\t' : 'IMG\tbroken\t') + url + '\t' + im.getAttribute('src'));
    }
    var as = d.querySelectorAll('a[href]'), pending = 1;
    function fin() { if (--pending === 0) done(); }
    for (var k = 0; k < as.length; k++) {
      var h = as[k].getAttribute('href');
      if (h.charAt(0) === '#') { if (!d.getElementById(h.slice(1))) say('LINK\tbroken\t' + url + '\t' + h); else say('LINK\tok\t' + url + '\t' + h); continue; }
      var abs = new URL(h, base).href;
      if (abs.indexOf('file:') !== 0) { say('LINK\texternal\t' + url + '\t' + h); continue; }
      pending++;
      (function (h, abs) {
        var x = new XMLHttpRequest();
        x.onload = function () { say('LINK\tok\t' + url + '\t' + h); fin(); };
        x.onerror = function () { say('LINK\tbroken\t' + url + '\t' + h); fin(); };
        try { x.open('GET', abs); x.send(); } catch (e) { say('LINK\tbroken\t' + url + '\t' + h); fin(); }
      })(h, abs);
    }
    var ns = d.querySelectorAll('[data-src]');
    for (var j = 0; j < ns.length; j++) {
      var e = ns[j], v = e.querySelector('.v'), c = e.closest('[data-h5]');
      var h5 = c ? new URL(c.getAttribute('data-h5'), base).pathname : '';
      say('NUM\t' + decodeURIComponent(h5) + '\t' + e.getAttribute('data-src') + '\t' +
          (e.hasAttribute('data-attr') ? '@' + e.getAttribute('data-attr') : e.getAttribute('data-i')) + '\t' +
          (v ? v.textContent : e.textContent));
    }
    fin();
  };
  f.src = url;
  document.body.appendChild(f);
}
pages.forEach(check);
JS
    echo '</script></body></html>'
} >"$CK/check.html"
chrome c --virtual-time-budget=60000 --dump-dom "$(fileurl "$CK/check.html")" >"$W/dom.html" 2>"$W/console.txt"
sed -n '/<pre id="out">/,/END/p' "$W/dom.html" | sed 's/.*<pre id="out">//' |
    sed 's/&amp;/\&/g; s/&lt;/</g; s/&gt;/>/g; s/&quot;/"/g; s/&#39;/'"'"'/g' >"$W/res.txt"
bad=0
grep -q '^END$' "$W/res.txt" || { echo "browser: the check page did not finish (dump: $(wc -c <"$W/dom.html") bytes)"; bad=1; }
# console messages of the pages (the check page logs nothing)
grep 'CONSOLE' "$W/console.txt" | grep -v '/.check' >"$W/cons.txt"
if [ -s "$W/cons.txt" ]; then echo "browser: console messages:"; sed 's/^/  /' "$W/cons.txt"; bad=1; fi
np=$(grep -c '^PAGE	.*	ok$' "$W/res.txt")
ni=$(grep -c '^IMG	ok' "$W/res.txt")
nl=$(grep -c '^LINK	ok' "$W/res.txt")
expect=$(echo $pages | wc -w)
[ "$np" = "$expect" ] || { echo "browser: $np of $expect pages read"; bad=1; }
grep -E '^(PAGE	.*	unreadable|IMG	broken|LINK	(broken|external))' "$W/res.txt" | sed 's/^/browser: /' | grep . && bad=1
# numbers: the page's 4 digits against the file's value
nn=0
while IFS='	' read -r kind f src idx text; do
    [ "$kind" = NUM ] || continue
    case $idx in
        @*) want=$("$BFQ" attr "$f" "$src" "${idx#@}" 2>/dev/null) ;;
        *) want=$("$BFQ" dump "$f" "$src" 2>/dev/null | tr -s ' \t' '\n\n' | grep . | sed -n "$((idx + 1))p") ;;
    esac
    if awk -v a="$text" -v b="$want" 'BEGIN { d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b
            exit !(b != "" && d <= 5e-4 * m + 1e-12) }'; then nn=$((nn + 1))
    else echo "browser: $f $src [$idx]: the page says '$text', the file '$want'"; bad=1; fi
done <"$W/res.txt"
[ "$nn" -gt 0 ] || { echo "browser: no number with a source on the pages"; bad=1; }
if [ -n "$SHOT" ]; then
    first=$(echo $pages | awk '{print $2}')
    chrome s1 --hide-scrollbars --window-size=1200,2400 --screenshot="$SHOT/screenshot_cohort.png" "$(fileurl "$OUTD/index.html")" >/dev/null 2>&1
    [ -n "$first" ] && chrome s2 --hide-scrollbars --window-size=1200,2400 \
        --screenshot="$SHOT/screenshot_$(dirname "$first").png" "$(fileurl "$OUTD/$first")" >/dev/null 2>&1
    [ -s "$SHOT/screenshot_cohort.png" ] || { echo "browser: no screenshot of the cohort page"; bad=1; }
fi
echo "browser: $np pages, $ni images, $nl links, $nn numbers checked"
exit $bad
