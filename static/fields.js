// The run condition: the preset and its numeric inputs.
//
// Rules:
// * A preset fills in its own vertical load, pull and duration (from /static/presets.json, the
//   server's own table). A field follows the preset until the user edits it; "preset value"
//   puts it back under the preset.
// * An empty or non-numeric field is an error shown at the field, never read as 0; Run stays
//   disabled while any field is in error.
// * A 422 from the API names a field (`wheel.pull_n`, `duration_s`, `pulls_n`, …); it is shown at
//   the input that sets it (see `INPUT_OF`), the rest beside the Run button.
// * Two modes: "single" (one lug at one pull: POST /api/jobs) and "compare" (several lugs at a
//   list of pulls on 1–20 replicate beds: POST /api/sweeps). A field of the other mode is hidden
//   and not read; the pulls follow the preset's pull as the single pull does.
"use strict";

const $ = (id) => document.getElementById(id);

/** The numeric inputs: id, the preset's value, and the rule beyond "a finite number". */
const NUMERIC = {
  load: { label: "vertical load", unit: "N", of: (p) => p.wheel.vertical_load_n, check: (v) => (v > 0 ? "" : "must be above 0 N") },
  pull: { label: "pull", unit: "N", of: (p) => p.wheel.pull_n, check: () => "", mode: "single" },
  pulls: { label: "pulls", unit: "N", of: (p) => p.wheel.pull_n, mode: "compare", list: true, check: () => "" },
  replicates: { label: "number of replicate beds", unit: "1 to 20", of: () => undefined, mode: "compare",
    check: (v) => (Number.isInteger(v) && v >= 1 && v <= 20 ? "" : "must be a whole number from 1 to 20") },
  duration: { label: "duration", unit: "s", of: (p) => p.run.duration_s, check: (v) => (v > 0 ? "" : "must be above 0 s") },
};

/** Most pulls in one comparison (the API takes at most 400 jobs: lugs × pulls × replicates). */
const MAX_PULLS = 10;
let mode = "single";

/** The input that sets each field the API may name in a 422. */
const INPUT_OF = {
  "wheel.vertical_load_n": "load",
  "wheel.pull_n": "pull",
  duration_s: "duration",
  "run.duration_s": "duration",
  preset: "preset",
  lug_id: "lug-select",
  lug_ids: "compare-lugs",
  pulls_n: "pulls",
  replicates: "replicates",
  lug: "name",
  "lug.name": "name",
  "lug.vertices_m": "vertices",
  name: "name",
  vertices_m: "vertices",
};

let presets = {};
const follows = { load: true, pull: true, pulls: true, replicates: true, duration: true };
let onValidity = () => {};

/** The input id for an API field, or null: `vertices_m[2]` → vertices; soil and run settings
 * other than the duration come with the preset. */
export function inputFor(field) {
  if (!field) return null;
  const base = field.replace(/\[\d+\]$/, "");
  if (INPUT_OF[base]) return INPUT_OF[base];
  if (field.startsWith("soil.") || field.startsWith("run.") || field === "contact_model") return "preset";
  return null;
}

/** Shows `message` at the input `id` (empty clears it). */
export function setFieldError(id, message) {
  const input = $(id);
  const out = $(`${id}-error`);
  if (!input || !out) return false;
  out.textContent = message;
  input.classList.toggle("invalid", Boolean(message));
  input.setAttribute("aria-invalid", message ? "true" : "false");
  return true;
}

/** Clears the errors the API gave (field checks are redone on every edit). */
export function clearApiErrors() {
  for (const id of ["preset", "lug-select", "compare-lugs", "name", "vertices", ...Object.keys(NUMERIC)]) {
    const out = $(`${id}-error`);
    if (out && out.dataset.api === "true") { setFieldError(id, ""); delete out.dataset.api; }
  }
}

/** Shows an API refusal at its input; false when no input matches (the caller shows it). */
export function showApiError(e) {
  const id = inputFor(e.field);
  if (!id || !setFieldError(id, e.message)) return false;
  $(`${id}-error`).dataset.api = "true";
  $(id).focus();
  return true;
}

function hint(id) {
  const p = presets[$("preset").value];
  const v = p ? NUMERIC[id].of(p) : undefined;
  const h = $(`${id}-preset`);
  h.hidden = follows[id] || v === undefined;
  h.textContent = `preset value ${v} ${NUMERIC[id].unit}`;
}

/** A list of pulls: numbers separated by commas or spaces, each once; a message when it does not read. */
export function parsePulls(raw) {
  const parts = raw.split(/[,;\s]+/).filter((t) => t !== "");
  if (parts.length === 0) return { msg: "Enter at least one pull (N), e.g. 4, 6, 8." };
  const bad = parts.find((t) => !Number.isFinite(Number(t)));
  if (bad !== undefined) return { msg: `\u201c${bad}\u201d is not a number: give pulls in N, separated by commas.` };
  const values = [...new Set(parts.map(Number))];
  if (values.length > MAX_PULLS) return { msg: `At most ${MAX_PULLS} pulls.` };
  return { values };
}

/** The field's value (a list for the pulls), or null with its error shown. */
function readNumber(id) {
  const raw = $(id).value.trim();
  const { label, unit, check, list } = NUMERIC[id];
  let msg = "", value = null;
  if (list) {
    const r = parsePulls(raw);
    msg = r.msg || "";
    value = r.values ?? null;
  } else if (raw === "") msg = `Enter the ${label} (${unit}).`;
  else if (!Number.isFinite(Number(raw))) msg = `The ${label} must be a number (${unit}).`;
  else {
    value = Number(raw);
    msg = check(value) ? `The ${label} ${check(value)}.` : "";
  }
  // the API's word on this value stands until the field is edited or the run is tried again
  if (!msg && $(`${id}-error`).dataset.api === "true") return value;
  setFieldError(id, msg);
  return msg ? null : value;
}

/** The fields the current mode reads. */
const active = () => Object.keys(NUMERIC).filter((id) => !NUMERIC[id].mode || NUMERIC[id].mode === mode);

/** Whether every field of the current mode reads (each shows its own error). */
export function fieldsValid() {
  return active().map(readNumber).every((v) => v !== null);
}

/** Switches between one run ("single") and a comparison ("compare"): shows that mode's fields. */
export function setMode(m) {
  mode = m;
  for (const id of Object.keys(NUMERIC)) {
    const own = !NUMERIC[id].mode || NUMERIC[id].mode === m;
    $(id).closest(".field-group").hidden = !own;
  }
}

/** The body of POST /api/sweeps but for the lugs, or null when a field is in error. */
export function sweepCondition() {
  const [load, pulls, replicates, duration] = ["load", "pulls", "replicates", "duration"].map(readNumber);
  if (load === null || pulls === null || replicates === null || duration === null) return null;
  return { preset: $("preset").value, duration_s: duration, wheel: { vertical_load_n: load }, pulls_n: pulls, replicates };
}

/** Puts a stored sweep in the form (the comparison fields): its summary (GET /api/sweeps) and the
 * scenario of one of its jobs, which carries the load and duration the summary does not. */
export function setSweepCondition(summary, scenario) {
  if (presets[summary.preset]) $("preset").value = summary.preset;
  const p = presets[$("preset").value];
  const values = {
    load: scenario ? scenario.wheel.vertical_load_n : p && p.wheel.vertical_load_n,
    pulls: (summary.pulls_n || []).join(", "),
    replicates: summary.replicates ?? 1,
    duration: scenario ? scenario.run.duration_s : p && p.run.duration_s,
  };
  for (const [id, v] of Object.entries(values)) {
    if (v === undefined || v === null) continue;
    $(id).value = String(v);
    follows[id] = Boolean(p) && String(NUMERIC[id].of(p)) === String(v);
    hint(id);
  }
  applyPreset();
}

/** The run options of POST /api/jobs, or null when a field is in error. */
export function condition() {
  const [load, pull, duration] = ["load", "pull", "duration"].map(readNumber);
  if (load === null || pull === null || duration === null) return null;
  return { preset: $("preset").value, duration_s: duration, wheel: { vertical_load_n: load, pull_n: pull } };
}

function applyPreset() {
  const p = presets[$("preset").value];
  if (!p) return;
  for (const id of Object.keys(NUMERIC)) {
    if (follows[id] && NUMERIC[id].of(p) !== undefined) $(id).value = String(NUMERIC[id].of(p));
    hint(id);
  }
  const d = p.soil;
  $("preset-note").textContent =
    `${d.disc_count.toLocaleString("en")} discs, bin ${d.width_m} m wide; preset loads ` +
    `${p.wheel.vertical_load_n} N / ${p.wheel.pull_n} N, ${p.run.duration_s} s`;
  clearApiErrors();
  onValidity();
}

/** Puts a stored job's condition in the form; a value equal to its preset's follows the preset. */
export function setCondition(scenario) {
  if (presets[scenario.preset]) $("preset").value = scenario.preset;
  const p = presets[$("preset").value];
  const values = { load: scenario.wheel.vertical_load_n, pull: scenario.wheel.pull_n, duration: scenario.run.duration_s };
  for (const id of Object.keys(values)) {
    $(id).value = String(values[id]);
    follows[id] = Boolean(p) && NUMERIC[id].of(p) === values[id];
    hint(id);
  }
  applyPreset();
}

/** Reads the presets and wires the inputs; `changed` runs whenever validity may have changed. */
export async function initFields(changed) {
  onValidity = changed;
  // the API's own list when the server has it (GET /api/presets), else the form's copy of it
  let r = await fetch("/api/presets");
  if (!r.ok) r = await fetch("/static/presets.json");
  let list = await r.json();
  if (!Array.isArray(list)) list = Array.isArray(list.presets) ? list.presets : await (await fetch("/static/presets.json")).json();
  const select = $("preset");
  select.innerHTML = "";
  for (const p of list) {
    presets[p.preset] = p;
    const o = document.createElement("option");
    o.value = o.textContent = p.preset;
    select.append(o);
  }
  select.value = presets["quick-standard"] ? "quick-standard" : list[0].preset;
  select.addEventListener("change", applyPreset);
  for (const id of Object.keys(NUMERIC)) {
    $(id).addEventListener("input", () => {
      follows[id] = false;
      delete $(`${id}-error`).dataset.api;
      hint(id);
      readNumber(id);
      onValidity();
    });
    $(`${id}-preset`).addEventListener("click", () => { follows[id] = true; applyPreset(); readNumber(id); });
  }
  applyPreset();
}
