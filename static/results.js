// A done job on the page: its condition, its figures (with their standard error when result.json
// carries `uncertainty`), flags where a figure needs reading with care, every plot, the downloads,
// and the comparison of the lugs run under the same condition.
//
// Flags:
// * R < 0: the rolling resistance of a lug is the integral of the soil's reaction along the
//   direction of travel, against it. On the exit side the soil springs back and pushes the
//   leaving lug forward and up; when that push outweighs the entry-side resistance (high slip,
//   a lug that digs deep), R is negative. Then F = T − R is larger than T and F/T > 1: the
//   ratio is no longer an efficiency bounded by 1, the soil returns work stored on entry.
// * The pull not held: the wheel was dragged back; its figures describe a failing pass.
// * Not steady (result.json's `uncertainty.steadiness`): slip or sinkage drifts across the
//   window, so the means depend on the window.
"use strict";

import { api, el, num, percent } from "./api.js";

/** The plots every done job has, with what each shows (GET /api/jobs/{id}/plots/{file}.svg). */
export const PLOTS = [
  ["lug_forces_world", "lug forces (world axes)"],
  ["lug_forces_wheel", "lug forces (wheel axes)"],
  ["lug_thrust", "lug thrust"],
  ["slip", "slip"],
  ["sinkage", "sinkage"],
  ["forces", "wheel forces"],
];

export const R_NEGATIVE =
  "R < 0: on the exit side the soil springs back and pushes the leaving lug forward, more than " +
  "it resists the lug on entry. That is physical at high slip; F = T − R then exceeds T.";
export const F_OVER_T =
  "F/T > 1 follows from R < 0: the soil gives back work stored on the entry side, so the ratio " +
  "is not an efficiency bounded by 100 % here.";

/** [label, path in result.json, unit, digits, scale, key of the standard error]. */
const FIGURES = [
  ["thrust T", "lug.thrust_n", "N", 3, 1, "thrust_n"],
  ["rolling resistance R", "lug.rolling_resistance_n", "N", 3, 1, "rolling_resistance_n"],
  ["tractive force F = T − R", "lug.tractive_force_n", "N", 3, 1, "tractive_force_n"],
  ["tractive efficiency F/T", "lug.tractive_efficiency", "%", 1, 100, "tractive_efficiency"],
  ["slip", "slip", "", 3, 1, "slip"],
  ["sinkage", "sinkage_m", "mm", 1, 1000, "sinkage_m"],
  ["net traction (wheel)", "wheel.net_traction_n", "N", 3, 1, "net_traction_n"],
];

const at = (obj, path) => path.split(".").reduce((o, k) => (o == null ? undefined : o[k]), obj);
const $ = (id) => document.getElementById(id);

function flagFor(path, r) {
  const R = at(r, "lug.rolling_resistance_n");
  const eff = at(r, "lug.tractive_efficiency");
  if (path === "lug.rolling_resistance_n" && R < 0) return ["R < 0", R_NEGATIVE];
  if (path === "lug.tractive_efficiency" && eff > 1) return ["F/T > 100 %", F_OVER_T];
  return null;
}

function figuresTable(r) {
  const u = r.uncertainty && r.uncertainty.standard_error ? r.uncertainty : null;
  const meaningful = Array.isArray(r.meaningful_figures) ? r.meaningful_figures : null;
  const head = el("tr", {}, el("th", { text: "figure" }), el("th", { class: "num", text: "value" }));
  if (u) head.append(el("th", { class: "num", text: "± SE (batch means)" }));
  head.append(el("th", { text: "unit" }), el("th", { text: "" }));
  const body = el("tbody");
  for (const [label, path, unit, digits, scale, key] of FIGURES) {
    const v = at(r, path);
    const shown = meaningful && !meaningful.includes(path) ? null : v;
    const tr = el("tr", { "data-figure": path }, el("td", { text: label }),
      el("td", { class: "num value", text: num(shown, digits, scale) }));
    if (u) tr.append(el("td", { class: "num se", text: num(u.standard_error[key], digits, scale) }));
    tr.append(el("td", { text: unit }));
    const note = el("td", { class: "note" });
    const flag = flagFor(path, r);
    if (flag) note.append(el("span", { class: "flag", title: flag[1], tabindex: "0", text: `⚠ ${flag[0]}` }));
    if (shown === null && v !== undefined) note.append(el("span", { class: "muted", text: "not meaningful in this window" }));
    tr.append(note);
    body.append(tr);
  }
  const caption = el("caption", { text: "One lug's steady-state means" });
  const t = el("table", { class: "figures", id: "figures" }, caption, el("thead", {}, head), body);
  return t;
}

function notes(r) {
  const out = [];
  const w = r.steady_window_s || [];
  const u = r.uncertainty;
  let basis = `Mean over ${num(w[0], 2)}–${num(w[1], 2)} s, ${num(r.lug_passages, 1)} lug passages`;
  if (u && Number.isFinite(u.batches)) basis += `; SE from n = ${u.batches} batches of one passage`;
  out.push(el("p", { class: "muted", text: `${basis}.` }));
  if (r.pull_held === false) {
    out.push(el("p", { class: "flag-line", text:
      `⚠ The wheel did not hold its pull: ${r.stopped_reason || "it was dragged back"}` +
      (Number.isFinite(r.dragged_back_m) ? ` (${num(r.dragged_back_m, 3, 1000)} mm back).` : ".") }));
  }
  const st = u && u.steadiness;
  if (st && st.steady === false) {
    out.push(el("p", { class: "flag-line", text: `⚠ Not steady: ${st.reason || "slip or sinkage drifts across the window"}.` }));
  }
  return out;
}

function plots(jobId) {
  const tabs = el("div", { class: "tabs", role: "tablist" });
  const img = el("img", { id: "plot", class: "plot", alt: "" });
  const show = (stem, label, button) => {
    img.src = `/api/jobs/${jobId}/plots/${stem}.svg`;
    img.alt = label;
    tabs.querySelectorAll("button").forEach((b) => b.setAttribute("aria-selected", String(b === button)));
  };
  for (const [stem, label] of PLOTS) {
    const b = el("button", { type: "button", role: "tab", "data-plot": stem, text: label });
    b.addEventListener("click", () => show(stem, label, b));
    tabs.append(b);
  }
  show(PLOTS[0][0], PLOTS[0][1], tabs.firstChild);
  return [tabs, img];
}

/** The bed after the pass (GET /api/jobs/{id}/bed_after.svg, rendered by the worker at finish):
 * a server or a job older than that picture answers 404, and the page says it was not recorded. */
function bedAfter(jobId) {
  const box = el("div", { id: "bed-after-box" });
  const img = el("img", { id: "bed-after", class: "plot", alt: "the soil bed after the pass", src: `/api/jobs/${jobId}/bed_after.svg` });
  img.addEventListener("error", () => {
    box.replaceChildren(el("p", { class: "muted", id: "bed-after-missing", text: "The bed after the pass was not recorded for this job." }));
  });
  box.append(img, el("p", {}, el("a", { href: `/api/jobs/${jobId}/bed_after.svg`, download: `job-${jobId}-bed_after.svg`, text: "bed_after.svg" })));
  return box;
}

function downloads(jobId) {
  const links = [
    [`/api/jobs/${jobId}/result`, `job-${jobId}-result.json`, "result.json"],
    [`/api/jobs/${jobId}/lug_forces.csv`, `job-${jobId}-lug_forces.csv`, "lug_forces.csv"],
    ...PLOTS.map(([stem]) => [`/api/jobs/${jobId}/plots/${stem}.svg`, `job-${jobId}-${stem}.svg`, `${stem}.svg`]),
  ];
  const ul = el("ul", { class: "downloads", id: "downloads" });
  for (const [href, file, label] of links) ul.append(el("li", {}, el("a", { href, download: file, text: label })));
  return ul;
}

/** The job's condition in one line. */
export function describe(job, lugName) {
  const s = job.scenario || {};
  const w = s.wheel || {};
  return `Job ${job.id}: lug ${lugName}, ${s.preset}, ${num(w.vertical_load_n, 1)} N load, ` +
    `${num(w.pull_n, 2)} N pull, ${num((s.run || {}).duration_s, 2)} s`;
}

/** Shows a done job (a JobView with its result) in the results panel. */
export function showJob(job, lugName) {
  const r = job.result || {};
  const box = $("result-body");
  box.innerHTML = "";
  box.dataset.job = String(job.id);
  const perf = r.performance || {};
  box.append(el("h3", { id: "result-title", text: describe(job, lugName) }));
  if (Number.isFinite(perf.wall_s)) {
    box.append(el("p", { class: "muted", text: `${perf.particles} discs, ${perf.steps} steps, wall time ` +
      `${num(perf.wall_s, 1)} s${job.worker ? `, worker ${job.worker}` : ""}` }));
  }
  box.append(figuresTable(r), ...notes(r));
  box.append(el("h3", { text: "Plots" }), ...plots(job.id));
  box.append(el("h3", { text: "The bed after the pass" }), bedAfter(job.id));
  box.append(el("h3", { text: "Downloads" }), downloads(job.id));
  $("results").hidden = false;
  $("no-results").hidden = true;
  $("sweep-results").hidden = true;
  document.querySelector(".workbench").classList.remove("comparing");
}

// ---- the comparison under the same condition ----

function compareBy(key, up) {
  return (a, b) => {
    const x = a[key], y = b[key];
    const missing = (v) => v === null || v === undefined || (typeof v === "number" && !Number.isFinite(v));
    if (missing(x) || missing(y)) return missing(x) - missing(y);
    return (x < y ? -1 : x > y ? 1 : 0) * (up ? 1 : -1);
  };
}

let rows = [];
let sortKey = "rank", sortUp = true;

function renderComparison() {
  const body = document.querySelector("#comparison tbody");
  body.innerHTML = "";
  for (const r of [...rows].sort(compareBy(sortKey, sortUp))) {
    const tr = el("tr");
    const eff = el("td", { class: "num", text: percent(r.tractive_efficiency) });
    if (r.tractive_efficiency > 1) eff.append(" ", el("span", { class: "flag", title: F_OVER_T, text: "⚠" }));
    const R = el("td", { class: "num", text: num(r.rolling_resistance_n, 3) });
    if (r.rolling_resistance_n < 0) R.append(" ", el("span", { class: "flag", title: R_NEGATIVE, text: "⚠" }));
    const preview = el("td", {}, el("img", { src: `/api/lugs/${r.lug_id}/preview.svg`, width: "72", alt: `section of ${r.lug}` }));
    tr.append(el("td", { class: "num", text: String(r.rank ?? "–") }), el("td", { text: r.lug ?? "–" }), preview,
      el("td", { class: "num", text: num(r.thrust_n, 3) }), R, el("td", { class: "num", text: num(r.tractive_force_n, 3) }),
      eff, el("td", { class: "num", text: num(r.slip, 3) }), el("td", { class: "num", text: num(r.sinkage_m, 1, 1000) }));
    body.append(tr);
  }
}

/** The lugs side by side under the condition of job `id`. */
export async function showComparison(id) {
  const { data } = await api("GET", `/api/comparison?job_id=${id}`);
  rows = Array.isArray(data.rows) ? data.rows : [];
  const c = data.condition || {};
  $("condition").textContent = c.description ? `Condition: ${c.description}` : "";
  const n = Number(data.left_out) || 0;
  $("left-out").textContent = n > 0 ? `${n} done run${n === 1 ? "" : "s"} left out: figures not finite.` : "";
  renderComparison();
}

document.querySelectorAll("#comparison th[data-key]").forEach((th) => th.addEventListener("click", () => {
  const k = th.dataset.key;
  sortUp = sortKey === k ? !sortUp : true;
  sortKey = k;
  renderComparison();
}));
