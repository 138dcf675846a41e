// The history panel: the stored lugs (built-in first), the jobs and the comparisons (sweeps,
// GET /api/sweeps), newest first, to reopen. Reopening a lug selects it in the picker; reopening a
// job shows its results and puts its lug and condition back in the form, so that a second run at
// another load is one edit away; reopening a comparison ticks its lugs, puts its pulls and
// replicates back, follows it if it still runs, and shows its comparison.
"use strict";

import { api, el, listAll, num } from "./api.js";

/** The lugs by id, as last read. */
export const lugs = new Map();
let handlers = { lug: () => {}, job: () => {}, sweep: () => {}, refreshed: () => {} };

/** `onLug(lug)`, `onJob(id)` and `onSweep(summary)` run when an entry is reopened; `onRefresh(lugs)`
 * after every refresh (the lists that show the lugs elsewhere follow it). */
export function initHistory(onLug, onJob, onSweep, onRefresh = () => {}) {
  handlers = { lug: onLug, job: onJob, sweep: onSweep, refreshed: onRefresh };
}

function sweepItem(s) {
  const names = s.lug_ids.map((id) => (lugs.has(id) ? lugs.get(id).name : `lug ${id}`));
  const c = s.counts || {};
  const open = (c.queued || 0) + (c.running || 0);
  const status = open > 0 ? "running" : c.failed > 0 ? "failed" : "done";
  const b = el("button", { type: "button", class: "history-item", "data-sweep": String(s.id), title: `reopen comparison ${s.id}` },
    el("span", { class: "tag num", text: `#${s.id}` }),
    el("span", { class: "name", text: `${names.join(" vs ")} · ${s.preset}` }),
    el("span", { class: "num", text: `${s.pulls_n.map((p) => num(p, 2)).join(", ")} N × ${s.replicates}` }),
    el("span", { class: `status status-${status}`, text: `${c.done ?? 0}/${s.total}` }));
  b.addEventListener("click", () => handlers.sweep(s));
  return el("li", {}, b);
}

/** Whether the server deletes an unused lug (DELETE /api/lugs/{id}); set by the entry. */
export const canDelete = { value: false };

function lugItem(l) {
  const b = el("button", { type: "button", class: "history-item", "data-lug": String(l.id), title: `use lug ${l.name}` },
    el("img", { src: `/api/lugs/${l.id}/preview.svg`, alt: "", width: "64", height: "40", loading: "lazy" }),
    el("span", { class: "name", text: l.name }),
    el("span", { class: "tag", text: l.builtin ? "built-in" : `#${l.id}` }));
  b.addEventListener("click", () => handlers.lug(l));
  const li = el("li", { class: "with-action" }, b);
  if (!l.builtin && canDelete.value) {
    // a lug a job uses is kept (409 lug_in_use, its message says how many): shown beside it
    const note = el("span", { class: "field-error", role: "alert" });
    const del = el("button", { type: "button", class: "link", "data-delete-lug": String(l.id), title: `delete lug ${l.name}`, text: "delete" });
    del.addEventListener("click", async () => {
      try {
        await api("DELETE", `/api/lugs/${l.id}`);
        await refreshHistory();
      } catch (e) { note.textContent = e.message; }
    });
    li.append(del, note);
  }
  return li;
}

function jobItem(j) {
  const s = j.scenario || {};
  const w = s.wheel || {};
  const name = lugs.has(j.lug_id) ? lugs.get(j.lug_id).name : `lug ${j.lug_id}`;
  const b = el("button", { type: "button", class: "history-item", "data-job": String(j.id), title: `reopen job ${j.id}` },
    el("span", { class: "tag num", text: `#${j.id}` }),
    el("span", { class: "name", text: `${name} · ${s.preset}` }),
    el("span", { class: "num", text: `${num(w.vertical_load_n, 1)} N / ${num(w.pull_n, 2)} N` }),
    el("span", { class: `status status-${j.status}`, text: j.status }));
  b.addEventListener("click", () => handlers.job(j.id));
  return el("li", {}, b);
}

/** Reads the lugs and jobs again and redraws both lists; returns the lugs. */
export async function refreshHistory() {
  const [lugList, jobList, sweepList] = await Promise.all([listAll("/api/lugs"), listAll("/api/jobs"),
    listAll("/api/sweeps").catch(() => [])]);
  lugs.clear();
  for (const l of lugList) lugs.set(l.id, l);
  const lugUl = document.getElementById("history-lugs");
  lugUl.innerHTML = "";
  const sorted = [...lugList].sort((a, b) => (b.builtin - a.builtin) || (a.builtin ? a.id - b.id : b.id - a.id));
  for (const l of sorted) lugUl.append(lugItem(l));
  const jobUl = document.getElementById("history-jobs");
  jobUl.innerHTML = "";
  for (const j of [...jobList].reverse()) jobUl.append(jobItem(j));
  if (jobList.length === 0) jobUl.append(el("li", { class: "muted", text: "No jobs yet." }));
  const sweepUl = document.getElementById("history-sweeps");
  sweepUl.innerHTML = "";
  for (const s of [...sweepList].reverse()) sweepUl.append(sweepItem(s));
  if (sweepList.length === 0) sweepUl.append(el("li", { class: "muted", text: "No comparisons yet." }));
  handlers.refreshed(lugs);
  return lugs;
}
