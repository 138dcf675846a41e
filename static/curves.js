// Charts drawn in the page as SVG: the pull–slip and sinkage–pull curves of a comparison's lugs,
// and their lug-force curves overlaid.
//
// Rules:
// * A chart is drawn at the width of its box (never scaled down afterwards), so its 13 px labels
//   stay 13 px on screen; axes carry their quantity and unit, and a legend names each lug in its
//   colour (`colourOf`, the same colour everywhere on the page).
// * Curves are means over replicate beds: the line joins the mean at each pull (or angle); the
//   replicates themselves are drawn as small dots, so the scatter behind a mean is in sight.
//   A replicate whose wheel did not hold the pull is a hollow dot and is left out of the mean.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const PALETTE = ["#1d4ed8", "#b91c1c", "#047857", "#b45309", "#7c3aed", "#0e7490", "#be185d", "#4d7c0f"];

/** The colour of the `i`-th lug of a comparison. */
export const colourOf = (i) => PALETTE[i % PALETTE.length];

function node(tag, attrs = {}, text) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

/** About five round steps covering [lo, hi]. */
function ticks(lo, hi) {
  if (!(hi > lo)) { const d = Math.abs(lo) * 0.1 || 1; lo -= d; hi += d; }
  const raw = (hi - lo) / 5;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return { lo: Math.min(lo, out[0]), hi: Math.max(hi, out[out.length - 1]), values: out, step };
}

const label = (v, step) => {
  const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  return v.toFixed(Math.min(digits, 4));
};

/**
 * A line chart. `series`: [{name, colour, line: [[x, y]…], dots: [[x, y, hollow]…]}].
 * Returns the <svg>; `id` and `caption` name it for a reader and a test.
 */
export function lineChart({ id, title, xLabel, yLabel, series, width, height = 300 }) {
  const w = Math.max(360, Math.round(width || 520));
  const m = { left: 64, right: 12, top: 30, bottom: 50 };
  const legendRows = Math.ceil(series.length / Math.max(1, Math.floor((w - m.left) / 150)));
  m.bottom += 20 * legendRows;
  const all = series.flatMap((s) => [...s.line, ...(s.dots || [])]).filter((p) => Number.isFinite(p[0]) && Number.isFinite(p[1]));
  const svg = node("svg", { xmlns: SVG, id, class: "chart", width: w, height, viewBox: `0 0 ${w} ${height}`, role: "img", "aria-label": title });
  svg.append(node("title", {}, title));
  svg.append(node("text", { x: m.left, y: 18, class: "chart-title" }, title));
  if (all.length === 0) {
    svg.append(node("text", { x: w / 2, y: height / 2, "text-anchor": "middle", class: "chart-empty" }, "no finished replicate yet"));
    return svg;
  }
  const xs = ticks(Math.min(...all.map((p) => p[0])), Math.max(...all.map((p) => p[0])));
  const ys = ticks(Math.min(...all.map((p) => p[1])), Math.max(...all.map((p) => p[1])));
  const pw = w - m.left - m.right, ph = height - m.top - m.bottom;
  const X = (x) => m.left + ((x - xs.lo) / (xs.hi - xs.lo)) * pw;
  const Y = (y) => m.top + ph - ((y - ys.lo) / (ys.hi - ys.lo)) * ph;
  const grid = node("g", { class: "grid" });
  for (const v of xs.values) {
    grid.append(node("line", { x1: X(v), x2: X(v), y1: m.top, y2: m.top + ph }));
    grid.append(node("text", { x: X(v), y: m.top + ph + 16, "text-anchor": "middle", class: "tick" }, label(v, xs.step)));
  }
  for (const v of ys.values) {
    grid.append(node("line", { x1: m.left, x2: m.left + pw, y1: Y(v), y2: Y(v) }));
    grid.append(node("text", { x: m.left - 6, y: Y(v) + 4, "text-anchor": "end", class: "tick" }, label(v, ys.step)));
  }
  svg.append(grid);
  svg.append(node("rect", { x: m.left, y: m.top, width: pw, height: ph, class: "frame" }));
  svg.append(node("text", { x: m.left + pw / 2, y: m.top + ph + 34, "text-anchor": "middle", class: "axis-title" }, xLabel));
  svg.append(node("text", { x: 14, y: m.top + ph / 2, "text-anchor": "middle", class: "axis-title",
    transform: `rotate(-90 14 ${m.top + ph / 2})` }, yLabel));
  const perRow = Math.max(1, Math.floor((w - m.left) / 150));
  series.forEach((s, i) => {
    const g = node("g", { class: "series", "data-lug": s.name, stroke: s.colour, fill: s.colour });
    const pts = s.line.filter((p) => Number.isFinite(p[0]) && Number.isFinite(p[1]));
    if (pts.length > 1) g.append(node("polyline", { points: pts.map((p) => `${X(p[0])},${Y(p[1])}`).join(" "), fill: "none", "stroke-width": 2 }));
    for (const p of pts) g.append(node("circle", { cx: X(p[0]), cy: Y(p[1]), r: pts.length > 30 ? 0 : 4, class: "mean" }));
    for (const p of s.dots || []) {
      if (!Number.isFinite(p[0]) || !Number.isFinite(p[1])) continue;
      g.append(node("circle", { cx: X(p[0]), cy: Y(p[1]), r: 2.5, "fill-opacity": p[2] ? 0 : 0.45, "stroke-width": 1 }));
    }
    svg.append(g);
    const lx = m.left + (i % perRow) * 150, ly = height - 20 * legendRows + 20 * Math.floor(i / perRow) + 10;
    const item = node("g", { class: "legend" });
    item.append(node("line", { x1: lx, x2: lx + 22, y1: ly - 4, y2: ly - 4, stroke: s.colour, "stroke-width": 3 }));
    item.append(node("text", { x: lx + 28, y: ly }, s.name));
    svg.append(item);
  });
  return svg;
}

/** The mean of each group of `values` by key: [[key, mean]…] sorted by key. */
export function meansBy(pairs) {
  const by = new Map();
  for (const [k, v] of pairs) {
    if (!Number.isFinite(v)) continue;
    if (!by.has(k)) by.set(k, []);
    by.get(k).push(v);
  }
  return [...by.entries()].sort((a, b) => a[0] - b[0]).map(([k, vs]) => [k, vs.reduce((s, v) => s + v, 0) / vs.length]);
}

/** Reads lug_forces.csv into {angle_deg: [...], <column>: [...]}. */
export function parseCsv(text) {
  const [head, ...lines] = text.trim().split("\n");
  const cols = head.split(",");
  const out = Object.fromEntries(cols.map((c) => [c, []]));
  for (const l of lines) l.split(",").forEach((v, i) => out[cols[i]].push(Number(v)));
  return out;
}
