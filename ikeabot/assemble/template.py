"""The page report.html is made from: a string.Template with the style and the one small script.

The script does not draw anything; it records in `<body data-…>` whether
every embedded image and video decoded and whether any script error
happened, which the headless-browser test reads back (tests/assemble).
"""
from __future__ import annotations

from string import Template

PAGE = Template("""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>$title</title>
<script>
var reportErrors = [];
window.addEventListener("error", function (e) {
  reportErrors.push(e.message ? String(e.message) : "cannot load " + (e.target && e.target.tagName || "a resource"));
}, true);
</script>
<style>
:root { --ink: #1f2430; --muted: #5a6272; --line: #e3e6ee; --ok: #2f8f4e; --bad: #c0392b; --bg: #f7f8fb; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: var(--ink);
       background: var(--bg); }
header { background: #20283a; color: #fff; padding: 22px 36px; }
header h1 { margin: 0 0 4px; font-size: 24px; font-weight: 600; }
header .sub { color: #b8c0d4; font-size: 14px; }
.badge { display: inline-block; padding: 3px 12px; border-radius: 14px; font-weight: 600; font-size: 14px;
         margin-top: 10px; }
.badge.ok { background: var(--ok); } .badge.bad { background: var(--bad); } .badge.partial { background: #8a6d1d; }
main { max-width: 1240px; margin: 0 auto; padding: 20px 36px 60px; }
section { background: #fff; border: 1px solid var(--line); border-radius: 10px; padding: 18px 22px; margin: 18px 0; }
section h2 { margin: 0 0 12px; font-size: 18px; }
section h2 .file { font: 13px ui-monospace, Menlo, Consolas, monospace; color: var(--muted); font-weight: normal;
                   margin-left: 8px; }
.figures { display: flex; flex-wrap: wrap; gap: 12px; }
.figure { border: 1px solid var(--line); border-radius: 8px; padding: 10px 14px; min-width: 150px; background: #fbfcfe; }
.figure .k { color: var(--muted); font-size: 12px; text-transform: uppercase; letter-spacing: .04em; }
.figure .v { font-size: 16px; font-weight: 600; }
.error { border-left: 4px solid var(--bad); background: #fdf1f0; padding: 10px 14px; border-radius: 4px; margin: 12px 0;
         font: 13px/1.45 ui-monospace, Menlo, Consolas, monospace; white-space: pre-wrap; }
.note { color: #7a5b00; font-size: 13px; }
.grid2 { display: grid; grid-template-columns: minmax(0, 1fr) minmax(0, 1fr); gap: 18px; }
img.picture { max-width: 100%; border: 1px solid var(--line); border-radius: 6px; background: #fff; }
.frames { display: flex; flex-wrap: wrap; gap: 10px; }
.frames figure { margin: 0; width: 290px; }
.frames img { width: 100%; border: 1px solid var(--line); border-radius: 6px; }
.frames figcaption { font-size: 12px; color: var(--muted); }
pre.code { margin: 0; padding: 12px 14px; background: #fafbfd; border: 1px solid var(--line); border-radius: 6px;
           font: 12.5px/1.5 ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; overflow: auto; max-height: 560px; }
.scroll { overflow: auto; }
.scroll.tall { max-height: 860px; border: 1px solid var(--line); border-radius: 6px; }
.tok-keyword { color: #8e3ab5; font-weight: 600; } .tok-type { color: #0f7c8c; } .tok-property { color: #a8570c; }
.tok-variable { color: #1f5fbf; } .tok-function { color: #b3261e; } .tok-parameter { color: #6b4fbb; font-style: italic; }
.tok-number { color: #2f7d32; } .tok-string { color: #2f7d32; } .tok-comment { color: #8a8f99; font-style: italic; }
.tok-operator { color: #444; } .tok-event { color: #c2185b; font-weight: 600; } .tok-label { color: #7a5b00; }
.tok-enumMember { color: #2f7d32; font-weight: 600; } .mod-declaration { text-decoration: underline dotted #bbb; }
table { border-collapse: collapse; width: 100%; font-size: 14px; }
table.narrow { width: auto; min-width: 420px; }
th, td { text-align: left; padding: 6px 10px; border-bottom: 1px solid var(--line); vertical-align: top; }
th { color: var(--muted); font-weight: 600; font-size: 12px; text-transform: uppercase; letter-spacing: .04em; }
td.ok { color: var(--ok); font-weight: 600; } td.bad { color: var(--bad); font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td:first-child { white-space: nowrap; }
.bar { display: inline-block; height: 10px; background: #4e79a7; border-radius: 3px; vertical-align: middle; }
code { font: 13px ui-monospace, Menlo, Consolas, monospace; }
video { max-width: 100%; border-radius: 6px; }
footer { color: var(--muted); font-size: 12px; text-align: center; margin-top: 30px; }
</style>
</head>
<body data-report-ok="pending">
<header>
  <h1>$title</h1>
  <div class="sub">$subtitle</div>
  <div class="badge $badge_class">$headline</div>
</header>
<main>
$body
<footer>written by <code>ikeabot assemble</code> · every picture is embedded in this file</footer>
</main>
<script>
(function () {
  function finish(videos) {
    var images = Array.prototype.slice.call(document.images);
    var broken = images.filter(function (im) { return !im.complete || im.naturalWidth === 0; });
    var badVideos = videos.filter(function (v) { return v.error || v.readyState < 1; });
    var errors = reportErrors;
    document.body.setAttribute("data-images", images.length + " images, " + broken.length + " broken");
    document.body.setAttribute("data-videos", videos.length + " videos, " + badVideos.length + " broken");
    document.body.setAttribute("data-svgs", String(document.querySelectorAll("svg").length));
    document.body.setAttribute("data-errors", errors.join(" | "));
    document.body.setAttribute("data-report-ok",
      (broken.length === 0 && badVideos.length === 0 && errors.length === 0) ? "yes" : "no");
  }
  window.addEventListener("load", function () {
    var videos = Array.prototype.slice.call(document.querySelectorAll("video"));
    var waiting = videos.filter(function (v) { return v.readyState < 1 && !v.error; });
    if (waiting.length === 0) { finish(videos); return; }
    var left = waiting.length, done = false;
    function one() { left -= 1; if (left === 0 && !done) { done = true; finish(videos); } }
    waiting.forEach(function (v) {
      v.addEventListener("loadedmetadata", one);
      v.addEventListener("error", one);
    });
    setTimeout(function () { if (!done) { done = true; finish(videos); } }, 5000);
  });
})();
</script>
</body>
</html>
""")
