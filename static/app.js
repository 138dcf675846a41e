// The lug drawing form: a canvas editor kept in step with the vertex list, live validation, a
// preview on the rim, submission to the API, progress, and the results.
"use strict";

const canvas = document.getElementById("canvas");
const ctx = canvas.getContext("2d");
const SCALE = 8000; // px per m: 5 mm = 40 px
const ORIGIN = { x: canvas.width / 2, y: canvas.height - 60 };
const RIM_RADIUS_M = 0.21;
let vertices = []; // [[x_m, y_m], ...]
let dragging = -1;

const toPx = ([x, y]) => [ORIGIN.x + x * SCALE, ORIGIN.y - y * SCALE];
const toM = (px, py) => [round((px - ORIGIN.x) / SCALE), round((ORIGIN.y - py) / SCALE)];
const round = (v) => Math.round(v * 1e4) / 1e4;

function segmentsCross(a, b, c, d) {
  const cr = (o, p, q) => (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0]);
  const d1 = cr(a, b, c), d2 = cr(a, b, d), d3 = cr(c, d, a), d4 = cr(c, d, b);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// The same rules as the server (which has the last word): returns a message, or "" when valid.
function validate(v) {
  if (v.length < 3) return "Add at least 3 vertices.";
  if (v.length > 64) return "At most 64 vertices.";
  for (let i = 0; i < v.length; i++) {
    if (!Number.isFinite(v[i][0]) || !Number.isFinite(v[i][1])) return `Vertex ${i} is not a number.`;
    for (let j = i + 1; j < v.length; j++) {
      if (v[i][0] === v[j][0] && v[i][1] === v[j][1]) return `Vertices ${i} and ${j} coincide.`;
    }
  }
  const n = v.length;
  for (let i = 0; i < n; i++) {
    for (let j = i + 1; j < n; j++) {
      if (j === i + 1 || (i === 0 && j === n - 1)) continue;
      if (segmentsCross(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n])) return `Edge ${i} crosses edge ${j}.`;
    }
  }
  let area = 0;
  for (let i = 0; i < n; i++) area += v[i][0] * v[(i + 1) % n][1] - v[(i + 1) % n][0] * v[i][1];
  if (Math.abs(area) < 1e-12) return "The polygon has zero area.";
  if (Math.min(...v.map((p) => p[1])) > 0) return "The lug must reach the rim (lowest y ≤ 0).";
  if (Math.max(...v.map((p) => p[1])) > 0.1) return "The lug may stand at most 10 cm off the rim.";
  return "";
}

function draw() {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.strokeStyle = "#eee";
  for (let x = ORIGIN.x % 40; x < canvas.width; x += 40) { ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, canvas.height); ctx.stroke(); }
  for (let y = ORIGIN.y % 40; y < canvas.height; y += 40) { ctx.beginPath(); ctx.moveTo(0, y); ctx.lineTo(canvas.width, y); ctx.stroke(); }
  // the rim: an arc of the wheel's radius through the origin
  ctx.strokeStyle = "#777"; ctx.lineWidth = 3; ctx.beginPath();
  for (let px = 0; px <= canvas.width; px += 4) {
    const x = (px - ORIGIN.x) / SCALE;
    const y = Math.sqrt(Math.max(RIM_RADIUS_M ** 2 - x * x, 0)) - RIM_RADIUS_M;
    const [, py] = toPx([x, y]);
    px === 0 ? ctx.moveTo(px, py) : ctx.lineTo(px, py);
  }
  ctx.stroke(); ctx.lineWidth = 1;
  if (vertices.length > 0) {
    ctx.fillStyle = validate(vertices) ? "rgba(200,60,60,0.35)" : "rgba(74,123,183,0.6)";
    ctx.beginPath();
    vertices.forEach((p, i) => { const [x, y] = toPx(p); i ? ctx.lineTo(x, y) : ctx.moveTo(x, y); });
    ctx.closePath(); ctx.fill(); ctx.stroke();
    ctx.fillStyle = "#000";
    vertices.forEach((p, i) => { const [x, y] = toPx(p); ctx.fillRect(x - 3, y - 3, 6, 6); ctx.fillText(String(i), x + 5, y - 5); });
  }
  ctx.fillStyle = "#333"; ctx.fillText("rotation →", canvas.width - 80, 15);
}

function sync(fromText) {
  if (fromText) {
    vertices = document.getElementById("vertices").value.split("\n").map((l) => l.trim()).filter((l) => l)
      .map((l) => l.split(/[,\s]+/).map(Number));
  } else {
    document.getElementById("vertices").value = vertices.map((p) => `${p[0]}, ${p[1]}`).join("\n");
  }
  const msg = validate(vertices);
  const out = document.getElementById("validation");
  out.textContent = msg || "Valid lug.";
  out.className = msg ? "bad" : "good";
  document.getElementById("submit").disabled = Boolean(msg);
  draw();
}

function nearest(px, py) {
  let best = -1, bestD = 64;
  vertices.forEach((p, i) => { const [x, y] = toPx(p); const d = (x - px) ** 2 + (y - py) ** 2; if (d < bestD) { best = i; bestD = d; } });
  return best;
}

canvas.addEventListener("mousedown", (e) => {
  const i = nearest(e.offsetX, e.offsetY);
  if (i >= 0) { dragging = i; return; }
  vertices.push(toM(e.offsetX, e.offsetY));
  sync(false);
});
canvas.addEventListener("mousemove", (e) => { if (dragging >= 0) { vertices[dragging] = toM(e.offsetX, e.offsetY); sync(false); } });
window.addEventListener("mouseup", () => { dragging = -1; });
canvas.addEventListener("dblclick", (e) => { const i = nearest(e.offsetX, e.offsetY); if (i >= 0) { vertices.splice(i, 1); sync(false); } });
document.getElementById("vertices").addEventListener("input", () => sync(true));
document.getElementById("clear").addEventListener("click", () => { vertices = []; sync(false); });

async function api(method, path, body) {
  const r = await fetch(path, { method, headers: { "content-type": "application/json" }, body: body ? JSON.stringify(body) : undefined });
  const data = await r.json().catch(() => ({}));
  if (!r.ok) throw new Error(data.error ? `${data.error.message}${data.error.field ? ` (${data.error.field})` : ""}` : `HTTP ${r.status}`);
  return data;
}

// A figure for the page: "–" when it is missing or not a finite number (a NaN is stored as null).
const num = (v, digits, scale = 1) => (typeof v === "number" && Number.isFinite(v) ? (scale * v).toFixed(digits) : "–");
const percent = (v) => (num(v, 0, 100) === "–" ? "–" : `${num(v, 0, 100)}%`);

// Sorts missing values last whatever the direction, numbers as numbers, names as text.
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
  const sorted = [...rows].sort(compareBy(sortKey, sortUp));
  body.innerHTML = "";
  for (const r of sorted) {
    const tr = document.createElement("tr");
    const cells = [r.rank ?? "–", r.lug ?? "–", null, num(r.thrust_n, 3), num(r.rolling_resistance_n, 3),
      num(r.tractive_force_n, 3), percent(r.tractive_efficiency), num(r.slip, 3), num(r.sinkage_m, 1, 1000)];
    cells.forEach((c, i) => {
      const td = document.createElement("td");
      if (i === 2) { const img = document.createElement("img"); img.src = `/api/lugs/${r.lug_id}/preview.svg`; img.width = 120; td.appendChild(img); }
      else td.textContent = String(c);
      tr.appendChild(td);
    });
    body.appendChild(tr);
  }
}

// The comparison under the condition of job `id`: the condition above the table, and how many
// done runs were left out for figures that are not finite.
async function showComparison(id) {
  const table = await api("GET", `/api/comparison?job_id=${id}`);
  rows = Array.isArray(table.rows) ? table.rows : [];
  const c = table.condition || {};
  document.getElementById("condition").textContent = c.description ? `Condition: ${c.description}` : "";
  const n = Number(table.left_out) || 0;
  document.getElementById("left-out").textContent =
    n > 0 ? `${n} done run${n === 1 ? "" : "s"} left out: figures not finite.` : "";
  renderComparison();
}
document.querySelectorAll("#comparison th[data-key]").forEach((th) => th.addEventListener("click", () => {
  const k = th.dataset.key; sortUp = sortKey === k ? !sortUp : true; sortKey = k; renderComparison();
}));

document.getElementById("submit").addEventListener("click", async () => {
  const err = document.getElementById("error");
  err.textContent = "";
  const status = document.getElementById("status");
  try {
    const lug = await api("POST", "/api/lugs", { name: document.getElementById("name").value, vertices_m: vertices });
    const preset = document.getElementById("preset").value;
    const pull = Number(document.getElementById("pull").value);
    const job = await api("POST", "/api/jobs", {
      lug_id: lug.id, preset, duration_s: Number(document.getElementById("duration").value),
      wheel: { vertical_load_n: Number(document.getElementById("load").value), pull_n: pull },
    });
    let j = job;
    while (j.status === "queued" || j.status === "running") {
      status.textContent = `${j.status} (${num(j.progress, 0, 100)}%)`;
      document.getElementById("progress").value = Number(j.progress) || 0;
      await new Promise((r) => setTimeout(r, 500));
      j = await api("GET", `/api/jobs/${job.id}`);
    }
    // "done" only once the page shows everything (a reader waiting for it finds the table filled)
    status.textContent = j.status === "done" ? "reading the results" : j.status;
    document.getElementById("progress").value = j.status === "done" ? 1 : 0;
    if (j.status !== "done") { err.textContent = j.error || `the job ended ${j.status}`; return; }
    const r = j.result || {};
    const l = r.lug || {};
    document.getElementById("summary").textContent =
      `slip ${num(r.slip, 3)}, sinkage ${num(r.sinkage_m, 1, 1000)} mm; a single lug: thrust ${num(l.thrust_n, 3)} N, ` +
      `rolling resistance ${num(l.rolling_resistance_n, 3)} N, tractive force ${num(l.tractive_force_n, 3)} N (${percent(l.tractive_efficiency)})`;
    document.getElementById("plot").src = `/api/jobs/${job.id}/plots/lug_forces_world.svg`;
    // the run is done whatever the comparison answers
    try { await showComparison(job.id); } catch (e) { err.textContent = `comparison: ${e.message}`; }
    status.textContent = "done";
  } catch (e) {
    err.textContent = e.message;
    status.textContent = "failed";
  }
});

sync(false);
