// The live preview's page (served as GET / by preview_server.cpp): plain HTML and script, no external files,
// so that it works offline and on a machine without a network. It polls /stats twice a second and reloads
// /image.png only when the image changed (image_version), one request at a time. It leaves facts in data-
// attributes (the loaded image's size, the polls done) and script errors in #errors, for the tests and for a
// human reading the page.
#include "tools/preview/preview_server.h"

namespace rl {

const char* previewPageHtml() {
    return R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>raylab preview</title>
<style>
  body { background: #1e1e1e; color: #ddd; font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; }
  h1 { font-size: 1.2em; margin: 0 0 .6em; }
  #film { display: block; border: 1px solid #444; image-rendering: pixelated; max-width: 100%; background: #000; }
  table { border-collapse: collapse; margin: .8em 0; }
  td { padding: .1em 1.2em .1em 0; } td:first-child { color: #999; }
  #status.done { color: #8c8; } #status.lost { color: #d96; }
  svg { background: #111; border: 1px solid #444; }
  #errors { color: #f66; white-space: pre-wrap; }
</style>
</head>
<body data-polls="0">
<h1 id="title">raylab preview</h1>
<div id="status">connecting&hellip;</div>
<img id="film" alt="the current estimate">
<table>
  <tr><td>iterations</td><td id="iterations">0</td></tr>
  <tr><td>rendering time</td><td id="seconds">0</td></tr>
  <tr><td>rays per second</td><td id="rays">0</td></tr>
  <tr><td>image</td><td id="size"></td></tr>
  <tr><td>device</td><td id="device"></td></tr>
  <tr id="rmse-row" hidden><td>RMSE vs reference</td><td id="rmse"></td></tr>
</table>
<svg id="curve" width="420" height="180" hidden></svg>
<pre id="errors"></pre>
<script>
"use strict";
const $ = (id) => document.getElementById(id);
const report = (what) => { $("errors").textContent += what + "\n"; };
window.addEventListener("error", (e) => report(e.message));
window.addEventListener("unhandledrejection", (e) => report(String(e.reason)));

const img = $("film");
let requested = -1, loading = false, polls = 0;
img.addEventListener("load", () => {
  loading = false;
  img.dataset.natural = img.naturalWidth + "x" + img.naturalHeight;
  img.dataset.version = String(requested);
  // Small renders are shown enlarged by a whole factor (pixelated), so that their pixels stay sharp.
  const k = Math.max(1, Math.floor(512 / Math.max(img.naturalWidth, img.naturalHeight)));
  img.style.width = img.naturalWidth * k + "px";
});
img.addEventListener("error", () => { loading = false; requested = -1; });

// RMSE against seconds, both axes logarithmic (the thesis's time-to-quality plot).
function drawCurve(points) {
  const svg = $("curve");
  if (points.length < 2) { svg.hidden = points.length === 0; return; }
  svg.hidden = false;
  const W = 420, H = 180, m = 34;
  const xs = points.map((p) => Math.log10(Math.max(p.seconds, 1e-6)));
  const ys = points.map((p) => Math.log10(Math.max(p.rmse, 1e-12)));
  const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  const sx = (x) => m + (x - x0) / ((x1 - x0) || 1) * (W - 2 * m);
  const sy = (y) => H - m - (y - y0) / ((y1 - y0) || 1) * (H - 2 * m);
  const d = xs.map((x, i) => (i ? "L" : "M") + sx(x).toFixed(1) + " " + sy(ys[i]).toFixed(1)).join(" ");
  const f = (v) => Number(Math.pow(10, v).toPrecision(3));
  svg.innerHTML =
    `<path d="${d}" fill="none" stroke="#6af" stroke-width="2"/>` +
    `<text x="${m}" y="${H - 10}" fill="#999" font-size="11">${f(x0)} s</text>` +
    `<text x="${W - m}" y="${H - 10}" fill="#999" font-size="11" text-anchor="end">${f(x1)} s</text>` +
    `<text x="4" y="${m - 8}" fill="#999" font-size="11">RMSE ${f(y1)}</text>` +
    `<text x="4" y="${H - m + 14}" fill="#999" font-size="11">${f(y0)}</text>`;
}

function show(s) {
  $("title").textContent = "raylab: " + s.title;
  $("iterations").textContent = s.iterations;
  $("seconds").textContent = s.seconds.toFixed(2) + " s";
  $("rays").textContent = (s.rays_per_second * 1e-6).toFixed(2) + " M";
  $("size").textContent = s.width + " x " + s.height;
  $("device").textContent = s.device;
  const curve = s.rmse_curve;
  $("rmse-row").hidden = curve.length === 0;
  if (curve.length) $("rmse").textContent = curve[curve.length - 1].rmse.toPrecision(4);
  drawCurve(curve);
  const st = $("status");
  st.className = s.done ? "done" : "";
  st.textContent = s.done ? (s.interrupted ? "interrupted" : "done") : "rendering";
}

async function poll() {
  try {
    const r = await fetch("/stats", { cache: "no-store" });
    if (!r.ok) throw new Error("/stats answered HTTP " + r.status);
    const s = await r.json();
    document.body.dataset.polls = String(++polls);
    document.body.dataset.iterations = String(s.iterations);
    show(s);
    if (s.image_version !== requested && !loading) {
      loading = true;
      requested = s.image_version;
      img.src = "/image.png?v=" + s.image_version;
    }
  } catch (e) {
    // The server goes away when the render ends (unless --preview-hold): not a script error.
    if (!(e instanceof TypeError)) report(e);
    $("status").className = "lost";
    $("status").textContent = "raylab is no longer serving (the render has ended); the last image stays";
    return;
  }
  setTimeout(poll, 500);
}
poll();
</script>
</body>
</html>
)HTML";
}

}  // namespace rl
