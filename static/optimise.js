// The optimisation page: choose a preset (its wheel, soil and condition), the objective and the
// budget, queue a study (POST /api/optimisations), watch its progress with the time left at the
// rate seen, cancel it, read its result (the confirmation on fresh beds first, the best section,
// the full report below, the files to download) and store the best section as a lug with one
// call (POST /api/optimisations/{id}/lug). Past studies are listed to reopen; `#<id>` in the
// address reopens one, so a reload keeps the page on the study it shows.
//
// Numbers are checked as numbers in the page; everything else is the server's to judge, and its
// 422 is shown at the input its `field` names (`search.budget` at the budget, `scenario.*` at
// the preset or the duration, anything else at the merged JSON).
"use strict";

import { api, ApiError, duration, el, fillStudyList, num, Poller, TimeLeft } from "./api.js";

const $ = (id) => document.getElementById(id);
const POLL_MS = 700;
/** The inputs that can hold a refusal. */
const INPUTS = ["preset", "duration", "objective", "initial", "beds-first", "beds-max", "budget", "confirm-beds", "more"];
/** The numeric inputs: id → [path in the spec, lowest, highest]. */
const COUNTS = {
  initial: [["search", "initial"], 2, 1000],
  "beds-first": [["search", "beds_first"], 2, 100],
  "beds-max": [["search", "beds_max"], 2, 100],
  budget: [["search", "budget"], 1, 5000],
  "confirm-beds": [["confirm_beds"], 0, 100],
};

const poller = new Poller(POLL_MS);
let current = null; // the id of the study shown
const timeLeft = new TimeLeft(); // the time left at the rate seen

/** Clears every field error, then shows `message` at the input `field` names. */
function showError(message, field) {
  for (const id of [...INPUTS, "lug-name"]) {
    $(`${id}-error`).textContent = "";
    $(id).classList.remove("invalid");
  }
  $("error").textContent = "";
  if (!message) return;
  const at = fieldInput(field);
  const text = field ? `${field}: ${message}` : message;
  if (at) {
    $(`${at}-error`).textContent = text;
    $(at).classList.add("invalid");
  } else {
    $("error").textContent = text;
  }
}

/** The input a refusal's dotted `field` belongs to. */
function fieldInput(field) {
  if (!field) return null;
  if (field === "scenario.run.duration_s") return "duration";
  if (field === "scenario" || field.startsWith("scenario.")) return "preset";
  if (field === "objective") return "objective";
  for (const [id, [path]] of Object.entries(COUNTS)) if (field === path.join(".")) return id;
  return "more";
}

/** Sets `path` of the object `o` to `v`, making the objects on the way. */
function put(o, path, v) {
  let at = o;
  for (const k of path.slice(0, -1)) {
    if (typeof at[k] !== "object" || at[k] === null) at[k] = {};
    at = at[k];
  }
  at[path[path.length - 1]] = v;
}

/** The study spec the inputs make, or the first thing wrong with them (at its input). */
function request() {
  let more = {};
  if ($("more").value.trim() !== "") {
    try {
      more = JSON.parse($("more").value);
    } catch (e) {
      return { error: `not JSON: ${e.message}`, field: "more" };
    }
    if (typeof more !== "object" || more === null || Array.isArray(more)) {
      return { error: "a JSON object", field: "more" };
    }
  }
  const spec = structuredClone(more);
  const scenario = typeof spec.scenario === "object" && spec.scenario !== null ? spec.scenario : {};
  scenario.preset = $("preset").value;
  const d = $("duration").value.trim();
  if (d !== "") {
    const s = Number(d);
    if (!Number.isFinite(s) || s <= 0) return { error: "a duration in seconds above 0", field: "scenario.run.duration_s" };
    put(scenario, ["run", "duration_s"], s);
  }
  spec.scenario = scenario;
  spec.objective = $("objective").value;
  for (const [id, [path, lo, hi]] of Object.entries(COUNTS)) {
    const t = $(id).value.trim();
    if (t === "") continue;
    const n = Number(t);
    if (!Number.isInteger(n) || n < lo || n > hi) return { error: `a whole number from ${lo} to ${hi}`, field: path.join(".") };
    put(spec, path, n);
  }
  return { body: spec };
}

/** Checks the inputs as they change; Optimise is disabled while a study of this page runs. */
function check() {
  const r = request();
  showError(r.error || "", r.field);
  const busy = $("cancel").hidden === false;
  $("submit").disabled = Boolean(r.error) || busy;
}

async function submit() {
  const r = request();
  if (r.error) return showError(r.error, r.field);
  $("submit").disabled = true;
  try {
    const d = (await api("POST", "/api/optimisations", r.body)).data;
    open(d.id);
    refreshHistory();
  } catch (e) {
    if (e instanceof ApiError) showError(e.message, e.field);
    else showError(String(e.message || e));
    $("submit").disabled = false;
  }
}

function open(id) {
  current = id;
  timeLeft.reset();
  history.replaceState(null, "", `#${id}`);
  $("report").hidden = true;
  $("no-report").hidden = false;
  $("no-report").textContent = `Study #${id}: waiting for its result.`;
  $("saved").textContent = "";
  poller.start(() => poll(id));
}

async function poll(id) {
  let d;
  try {
    d = (await api("GET", `/api/optimisations/${id}`)).data;
  } catch (e) {
    poller.stop();
    showError(e instanceof ApiError && e.status === 404 ? `no study #${id}` : String(e.message || e));
    return;
  }
  if (id !== current) return;
  $("progress").value = d.progress;
  const s = d.simulations || {};
  let text = `#${d.id} ${d.status} · ${Math.round(100 * d.progress)} %`;
  if (d.status === "running") {
    text += ` · simulations ${s.done ?? 0} done, ${s.running ?? 0} running, ${s.queued ?? 0} queued`;
    const left = timeLeft.left(d.progress);
    if (Number.isFinite(left)) text += ` · at most about ${duration(left)} left`;
  }
  $("status").textContent = text;
  $("cancel").hidden = !(d.status === "queued" || d.status === "running");
  check();
  if (["done", "failed", "cancelled"].includes(d.status)) {
    poller.stop();
    refreshHistory();
    if (d.status === "done") showResult(d);
    else $("no-report").textContent = `Study #${d.id} ${d.status}${d.error ? `: ${d.error}` : "."}`;
  }
}

async function cancel() {
  if (current === null) return;
  try {
    await api("DELETE", `/api/optimisations/${current}`);
  } catch (e) {
    showError(e.message || String(e));
  }
}

/** "0.846 ± 0.020 (n = 3)" of an estimate. */
const est = (e) => (e ? `${num(e.mean, 3)}${e.ci95 === null || e.ci95 === undefined ? "" : ` ± ${num(e.ci95, 3)}`} (n = ${e.n})` : "–");
/** "+0.024 ± 0.009 (n = 6, Holm p = 0.001)" of a paired difference. */
const diff = (x) => {
  const sign = x.mean >= 0 ? "+" : "";
  const ci = x.ci95 === null || x.ci95 === undefined ? "" : ` ± ${num(x.ci95, 3)}`;
  const p = x.p_holm === null || x.p_holm === undefined ? "" : `, Holm p = ${num(x.p_holm, 3)}`;
  return `${sign}${num(x.mean, 3)}${ci} (n = ${x.n}${p})`;
};

/** The confirmation, the best section and its differences from the built-ins, then the report. */
function showResult(d) {
  const r = d.report.result;
  const o = r.config.objective.replaceAll("_", " ");
  const c = r.confirmation;
  if (!r.best) {
    $("confirmation").textContent = "No candidate survived the search.";
  } else if (c) {
    $("confirmation").replaceChildren(
      el("strong", { text: `On ${c.seeds.length} fresh beds: ${r.best} ${est(c.best)}, the best built-in ${c.builtin} ${est(c.builtin_objective)}` }),
      el("br"),
      el("span", { text: `difference ${diff(c.difference)}: ${c.difference.significant ? "significant" : "not significant"} (${o})` }));
    $("confirmation").className = `verdict ${c.difference.significant && c.difference.mean > 0 ? "good" : ""}`;
  } else {
    $("confirmation").textContent = `${r.best}: no confirmation on fresh beds was asked for (confirm_beds 0).`;
  }
  const sec = r.best_section;
  const mm = (v) => `${num(v, 1, 1000)} mm`;
  const rows = sec ? [
    ["best section", r.best],
    ["height · base · top", `${mm(sec.height_m)} · ${mm(sec.base_width_m)} · ${mm(sec.top_width_m)}`],
    ["lean of the leading face · tip rounding", `${num(sec.lead_lean_deg, 1)}° · ${mm(sec.tip_round_m)}`],
    [`${o} on the search's beds`, est(r.best_objective)],
    ...r.builtins.map((b) => [`best − ${b.name}`, diff(b.difference)]),
    ["runners-up it cannot be told from", String(r.runners_up.length)],
    ["simulations (search of its budget)", `${r.simulations.total} (${r.simulations.search} of ${r.simulations.budget})`],
    ["wall time", duration(d.report.run_wall_s)],
  ] : [];
  $("best").tBodies[0].replaceChildren(...rows.map(([k, x]) =>
    el("tr", {}, el("th", { text: k }), el("td", { class: "num", text: x }))));
  $("save-lug").disabled = !r.best_vertices_m;
  if (!$("lug-name").value) $("lug-name").value = `study ${d.id} best ${r.best || ""}`.trim();
  const files = `/api/optimisations/${d.id}/files`;
  $("downloads").replaceChildren(
    el("a", { href: `${files}/candidates.csv`, download: `study-${d.id}-candidates.csv`, text: "candidates.csv" }),
    el("a", { href: `${files}/study.json`, download: `study-${d.id}.json`, text: "study.json" }),
    el("a", { href: `${files}/report.html`, target: "_blank", text: "open the report page" }));
  $("report-frame").src = `${files}/report.html`;
  $("no-report").hidden = true;
  $("report").hidden = false;
}

async function saveLug() {
  if (current === null) return;
  showError("");
  try {
    const lug = (await api("POST", `/api/optimisations/${current}/lug`, { name: $("lug-name").value })).data;
    $("saved").replaceChildren(
      el("span", { text: `Stored as lug #${lug.id} “${lug.name}”: ` }),
      el("a", { href: "/", text: "run it on the workbench" }));
    $("saved").dataset.lug = String(lug.id);
  } catch (e) {
    $("lug-name-error").textContent = e.message || String(e);
    $("lug-name").classList.add("invalid");
  }
}

function refreshHistory() {
  return fillStudyList($("history-studies"), "/api/optimisations?limit=100", "study", "study", open);
}

/** The presets of the service, from GET /api/presets (its scenarios), else the form's copy. */
async function presets() {
  for (const path of ["/api/presets", "/static/presets.json"]) {
    try {
      const list = (await api("GET", path)).data;
      const names = (Array.isArray(list) ? list : list.presets || []).map((p) => p.preset || p.name).filter(Boolean);
      if (names.length) return names;
    } catch (_) { /* the next source */ }
  }
  return ["quick-linear"];
}

async function main() {
  const names = await presets();
  $("preset").replaceChildren(...names.map((n) => el("option", { value: n, text: n })));
  if (names.includes("quick-linear")) $("preset").value = "quick-linear";
  for (const id of INPUTS) $(id).addEventListener("input", check);
  $("submit").addEventListener("click", submit);
  $("cancel").addEventListener("click", cancel);
  $("save-lug").addEventListener("click", saveLug);
  check();
  await refreshHistory();
  const m = location.hash.match(/^#(\d+)$/);
  if (m) open(Number(m[1]));
  document.body.dataset.ready = "true";
}

main();
