// The history panel: the stored lugs (built-in first) and the jobs, newest first, to reopen.
// Reopening a lug selects it in the picker; reopening a job shows its results and puts its lug and
// condition back in the form, so that a second run at another load is one edit away.
"use strict";

import { el, listAll, num } from "./api.js";

/** The lugs by id, as last read. */
export const lugs = new Map();
let handlers = { lug: () => {}, job: () => {} };

/** `onLug(lug)` and `onJob(id)` run when an entry is reopened. */
export function initHistory(onLug, onJob) {
  handlers = { lug: onLug, job: onJob };
}

function lugItem(l) {
  const b = el("button", { type: "button", class: "history-item", "data-lug": String(l.id), title: `use lug ${l.name}` },
    el("img", { src: `/api/lugs/${l.id}/preview.svg`, alt: "", width: "64", height: "40", loading: "lazy" }),
    el("span", { class: "name", text: l.name }),
    el("span", { class: "tag", text: l.builtin ? "built-in" : `#${l.id}` }));
  b.addEventListener("click", () => handlers.lug(l));
  return el("li", {}, b);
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
  const [lugList, jobList] = await Promise.all([listAll("/api/lugs"), listAll("/api/jobs")]);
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
  return lugs;
}
