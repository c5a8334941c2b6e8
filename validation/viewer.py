"""An interactive 3-D view of curves for report.html: a small self-contained canvas viewer.

No network and no external script: the curve samples are embedded as JSON and
drawn with the HTML canvas 2-D API (orthographic projection; drag to rotate,
wheel to zoom, double-click to reset, a list to pick the curve).  Works in any
browser, headless ones included (no WebGL needed).

Examples
--------
>>> from splinecad import BSplineCurve, knots
>>> c = BSplineCurve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 1]], knots.clamped_uniform(4, 3), 3)
>>> html = viewer_html([curve_entry("demo", c)])
>>> "<canvas" in html and "splinecad-viewer" in html and "http" not in html
True
"""

from __future__ import annotations

import html as _html
import json
from typing import Any

import numpy as np


def curve_entry(name: str, curve: Any, *, note: str = "", samples: int = 240) -> dict[str, Any]:
    """One curve for the viewer: samples, control polygon and knots, padded to 3-D."""
    a, b = curve.domain

    def pad(p: np.ndarray) -> list[list[float]]:
        p = np.asarray(p, dtype=np.float64)
        if p.shape[1] == 1:
            p = np.hstack([np.arange(len(p), dtype=float)[:, None] / max(len(p) - 1, 1), p])
        if p.shape[1] == 2:
            p = np.hstack([p, np.zeros((len(p), 1))])
        return [[float(f"{x:.6g}") for x in row[:3]] for row in p]

    k = np.unique(curve.knots)
    k = k[(k >= a) & (k <= b)]
    return {"name": name, "note": note, "degree": int(curve.degree),
            "points": pad(curve(np.linspace(a, b, samples))),
            "control": pad(curve.control_points), "knots": pad(curve(k))}


_JS = r"""
(function(){
const data = JSON.parse(document.getElementById('splinecad-viewer-data').textContent);
const cv = document.getElementById('splinecad-viewer'), g = cv.getContext('2d');
const pick = document.getElementById('splinecad-viewer-pick');
data.forEach((c, i) => { const o = document.createElement('option'); o.value = i;
  o.textContent = c.name; pick.appendChild(o); });
let cur = 0, yaw = -0.6, pitch = 0.45, zoom = 1, drag = null;
function bounds(c){ const all = c.points.concat(c.control); const lo = [1e300,1e300,1e300],
  hi = [-1e300,-1e300,-1e300]; all.forEach(p => { for (let i = 0; i < 3; i++) {
  lo[i] = Math.min(lo[i], p[i]); hi[i] = Math.max(hi[i], p[i]); } });
  const mid = lo.map((v, i) => (v + hi[i]) / 2);
  const r = Math.max(1e-300, ...hi.map((v, i) => v - lo[i])) / 2; return [mid, r]; }
function proj(p, mid, r){ const x = (p[0]-mid[0])/r, y = (p[1]-mid[1])/r, z = (p[2]-mid[2])/r;
  const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
  const x1 = cy*x - sy*y, y1 = sy*x + cy*y;
  const y2 = cp*z - sp*y1;
  const s = 0.42 * Math.min(cv.width, cv.height) * zoom;
  return [cv.width/2 + s*x1, cv.height/2 - s*y2]; }
function line(ps, mid, r, color, w){ g.strokeStyle = color; g.lineWidth = w; g.beginPath();
  ps.forEach((p, i) => { const q = proj(p, mid, r);
    i ? g.lineTo(q[0], q[1]) : g.moveTo(q[0], q[1]); });
  g.stroke(); }
function dots(ps, mid, r, color, rad){ g.fillStyle = color;
  ps.forEach(p => { const q = proj(p, mid, r);
  g.beginPath(); g.arc(q[0], q[1], rad, 0, 2*Math.PI); g.fill(); }); }
function draw(){ const c = data[cur]; const [mid, r] = bounds(c);
  g.fillStyle = '#ffffff'; g.fillRect(0, 0, cv.width, cv.height);
  const o = [mid[0], mid[1], mid[2]];
  [[1,0,0,'#d62728','x'],[0,1,0,'#2ca02c','y'],[0,0,1,'#1f77b4','z']].forEach(a => {
    const e = [mid[0]+a[0]*r*0.3, mid[1]+a[1]*r*0.3, mid[2]+a[2]*r*0.3];
    line([o, e], mid, r, a[3], 1); const q = proj(e, mid, r); g.fillStyle = a[3];
    g.font = '11px sans-serif'; g.fillText(a[4], q[0]+3, q[1]-3); });
  line(c.control, mid, r, '#4169e1', 1); dots(c.control, mid, r, '#4169e1', 3);
  line(c.points, mid, r, '#111111', 2.5); dots(c.knots, mid, r, '#e41a1c', 4);
  g.font = '12px sans-serif'; const items = [['curve', '#111111'], ['control polygon', '#4169e1'],
    ['knots', '#e41a1c']];
  g.fillStyle = 'rgba(255,255,255,0.85)'; g.fillRect(cv.width-150, 8, 142, 62);
  items.forEach((it, i) => { g.fillStyle = it[1]; g.fillRect(cv.width-142, 18+i*18, 14, 4);
    g.fillStyle = '#222'; g.fillText(it[0], cv.width-122, 23+i*18); });
  g.fillStyle = '#222';
  g.fillText(c.name + ' (degree ' + c.degree + ')' + (c.note ? ': ' + c.note : ''), 10, 20);
  g.fillStyle = '#666';
  g.fillText('drag: rotate, wheel: zoom, double-click: reset', 10, cv.height-10);
  cv.dataset.drawn = String(Number(cv.dataset.drawn || 0) + 1); }
cv.addEventListener('mousedown', e => { drag = [e.clientX, e.clientY]; });
window.addEventListener('mouseup', () => { drag = null; });
window.addEventListener('mousemove', e => { if (!drag) return; yaw += (e.clientX-drag[0])*0.01;
  pitch += (e.clientY-drag[1])*0.01; drag = [e.clientX, e.clientY]; draw(); });
cv.addEventListener('wheel', e => { e.preventDefault(); zoom *= Math.exp(-e.deltaY*0.001);
  draw(); }, {passive: false});
cv.addEventListener('dblclick', () => { yaw = -0.6; pitch = 0.45; zoom = 1; draw(); });
pick.addEventListener('change', () => { cur = Number(pick.value); draw(); });
draw();
})();
"""


def viewer_html(entries: list[dict[str, Any]], *, width: int = 880, height: int = 480) -> str:
    """The viewer as an HTML fragment (canvas, curve list, inline data and script)."""
    data = json.dumps(entries, separators=(",", ":")).replace("</", "<\\/")
    return (f"<div class='viewer'><label>curve: <select id='splinecad-viewer-pick'></select>"
            f"</label><br><canvas id='splinecad-viewer' width='{width}' height='{height}'"
            f" style='border:1px solid #ccc' title='{_html.escape('3-D view of the curves')}'>"
            f"</canvas><script type='application/json' id='splinecad-viewer-data'>{data}"
            f"</script><script>{_JS}</script></div>")
