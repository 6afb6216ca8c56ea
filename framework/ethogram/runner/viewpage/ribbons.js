// ribbons.js -- the ethogram: one ribbon per robot, coloured by the behavior in control at
// each control cycle, learner choices (triangles above) and scene events (ticks below).
"use strict";

const LABEL_W = 92;     // px for the robot names
const ROW_H = 26;       // px per robot: 7 for choices, 13 ribbon, 6 for events
const AXIS_H = 18;      // px for the cycle axis

/** What happened to `agent` in control cycle `k` of `trial` (plain data, for tooltips/tests). */
function cycleInfo(trial, agent, k) {
  const d = trial.control[agent] ? trial.control[agent][k] : -1;
  const a = trial.active[agent] ? trial.active[agent][k] : -1;
  const decision = d >= 0 ? trial.decisions[d] : null;
  return {
    cycle: k,
    alive: d >= 0,
    winner: decision ? decision.winner : null,
    symbol: decision ? decision.symbol : "",
    kind: decision ? decision.kind : null,
    path: decision ? decision.path : [],
    suppressed: decision ? decision.suppressed : [],
    active: a >= 0 ? trial.actives[a] : [],
    choices: trial.choices.filter((c) => c[0] === k && c[1] === agent),
    events: trial.events.filter((e) => e[0] === k && e[1] === agent).map((e) => e[2]),
  };
}

/** A choice as one line: "history: A (UO; eval 40, E 55)". */
function choiceText(c) {
  const [, , learner, option, criterion, values] = c;
  const nums = Object.entries(values || {}).map(([k, v]) => `${k} ${fmt(v)}`);
  const why = [criterion, ...nums].filter((s) => s).join("; ");
  return `${learner}: ${option}${why ? ` (${why})` : ""}`;
}

class Ribbons {
  constructor(canvas, tooltip, onPick) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.tooltip = tooltip;
    this.onPick = onPick;
    this.trial = null;
    this.cursor = 0;
    canvas.addEventListener("mousemove", (e) => this.hover(e));
    canvas.addEventListener("mouseleave", () => { this.tooltip.hidden = true; });
    canvas.addEventListener("click", (e) => {
      const hit = this.hit(e);
      if (hit) this.onPick(hit.k + 1);   // the frame after cycle k: that cycle's result
    });
    canvas.addEventListener("wheel", (e) => this.zoom(e), { passive: false });
    canvas.addEventListener("dblclick", () => { this.view = [0, this.trial.cycles]; this.draw(); });
  }

  setTrial(trial, behaviours, events) {
    this.trial = trial;
    this.behaviours = behaviours;
    this.events = events;
    this.view = [0, Math.max(1, trial.cycles)];
    // runs of the same decision winner per agent: [start, end, winner]
    this.runs = {};
    for (const a of trial.agents) {
      const runs = [];
      const control = trial.control[a] || [];
      let start = 0, current;
      for (let k = 0; k <= control.length; k++) {
        const d = k < control.length ? control[k] : undefined;
        const w = d === undefined ? undefined : d < 0 ? -1 : trial.decisions[d].winner;
        if (k === 0) { current = w; continue; }
        if (w !== current) { runs.push([start, k, current]); start = k; current = w; }
      }
      this.runs[a] = runs;
    }
    const width = Math.max(480, this.canvas.parentElement.clientWidth);
    const dpr = window.devicePixelRatio || 1;
    this.cssW = width;
    this.cssH = AXIS_H + ROW_H * trial.agents.length + 4;
    this.canvas.width = Math.round(width * dpr);
    this.canvas.height = Math.round(this.cssH * dpr);
    this.canvas.style.height = `${this.cssH}px`;
    this.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  }

  x(c) {
    const [c0, c1] = this.view;
    return LABEL_W + (c - c0) / (c1 - c0) * (this.cssW - LABEL_W - 6);
  }

  cycleAt(px) {
    const [c0, c1] = this.view;
    return c0 + (px - LABEL_W) / (this.cssW - LABEL_W - 6) * (c1 - c0);
  }

  /** Draw with the cursor after cycle `cursor` - 1 (the frame's cycle count). */
  draw(cursor) {
    if (cursor !== undefined) this.cursor = cursor;
    const ctx = this.ctx, t = this.trial;
    if (!t) return;
    ctx.clearRect(0, 0, this.cssW, this.cssH);
    ctx.font = "12px system-ui, sans-serif";
    ctx.textBaseline = "middle";
    const [c0, c1] = this.view;
    t.agents.forEach((a, row) => {
      const top = AXIS_H + row * ROW_H;
      ctx.fillStyle = "#222";
      ctx.fillText(a, 4, top + 7 + 6.5);
      for (const [s, e, w] of this.runs[a]) {
        if (e <= c0 || s >= c1) continue;
        const x0 = this.x(Math.max(s, c0)), x1 = this.x(Math.min(e, c1));
        ctx.fillStyle = w === -1 ? "#f4f4f4" : w === null ? "#dddddd" : this.behaviours.get(w);
        ctx.fillRect(x0, top + 7, Math.max(0.6, x1 - x0), 13);
      }
      for (const c of t.choices) {
        if (c[1] !== a || c[0] < c0 || c[0] >= c1) continue;
        const x = this.x(c[0] + 0.5);
        ctx.fillStyle = c[3] === "observe" ? "#777" : this.behaviours.get(c[3]);
        ctx.strokeStyle = "#222"; ctx.lineWidth = 0.7;
        ctx.beginPath(); ctx.moveTo(x - 3.5, top); ctx.lineTo(x + 3.5, top);
        ctx.lineTo(x, top + 6.5); ctx.closePath(); ctx.fill(); ctx.stroke();
      }
      for (const ev of t.events) {
        if (ev[1] !== a || ev[0] < c0 || ev[0] >= c1) continue;
        const x = this.x(ev[0] + 0.5);
        ctx.strokeStyle = this.events.get(ev[2]); ctx.lineWidth = 2;
        ctx.beginPath(); ctx.moveTo(x, top + 20); ctx.lineTo(x, top + 26); ctx.stroke();
      }
    });
    // axis
    ctx.fillStyle = "#555"; ctx.strokeStyle = "#bbb"; ctx.lineWidth = 1;
    for (const v of niceTicks(c0, c1, 8)) {
      const x = this.x(v);
      if (x < LABEL_W - 1 || x > this.cssW) continue;
      ctx.beginPath(); ctx.moveTo(x, AXIS_H - 4); ctx.lineTo(x, AXIS_H); ctx.stroke();
      ctx.fillText(String(v), x + 2, 7);
    }
    ctx.fillText("cycle", 4, 7);
    if (this.cursor >= c0 && this.cursor <= c1) {
      const x = this.x(this.cursor);
      ctx.strokeStyle = "#000"; ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.moveTo(x, AXIS_H - 6); ctx.lineTo(x, this.cssH); ctx.stroke();
    }
  }

  hit(e) {
    const t = this.trial;
    if (!t) return null;
    const r = this.canvas.getBoundingClientRect();
    const px = e.clientX - r.left, py = e.clientY - r.top;
    const row = Math.floor((py - AXIS_H) / ROW_H);
    if (px < LABEL_W || row < 0 || row >= t.agents.length) return null;
    const k = Math.floor(this.cycleAt(px));
    if (k < 0 || k >= t.cycles) return null;
    return { agent: t.agents[row], k, px, py };
  }

  hover(e) {
    const hit = this.hit(e);
    const tip = this.tooltip;
    if (!hit) { tip.hidden = true; return; }
    const info = cycleInfo(this.trial, hit.agent, hit.k);
    tip.replaceChildren(...describe(this.trial, hit.agent, info));
    tip.hidden = false;
    const left = Math.min(hit.px + 14, this.cssW - 300);
    tip.style.left = `${Math.max(0, left)}px`;
    tip.style.top = `${hit.py + 14}px`;
  }

  zoom(e) {
    if (!this.trial) return;
    e.preventDefault();
    const r = this.canvas.getBoundingClientRect();
    const at = this.cycleAt(e.clientX - r.left);
    const [c0, c1] = this.view;
    const f = e.deltaY > 0 ? 1.25 : 0.8;
    const span = Math.min(this.trial.cycles, Math.max(10, (c1 - c0) * f));
    let n0 = at - (at - c0) * span / (c1 - c0);
    n0 = Math.max(0, Math.min(this.trial.cycles - span, n0));
    this.view = [n0, n0 + span];
    this.draw();
  }
}

/** Tooltip lines for one robot's cycle. */
function describe(trial, agent, info) {
  const t = (info.cycle * trial.period).toFixed(1);
  const lines = [el("div", {}, el("b", { text: `${agent}, cycle ${info.cycle}` }), ` (t = ${t} s)`)];
  if (!info.alive) { lines.push(el("div", { text: "not in the scene" })); return lines; }
  const sym = info.symbol ? ` [${info.symbol}]` : "";
  const kind = info.kind ? `, ${info.kind}` : "";
  lines.push(el("div", {}, "in control: ", el("b", { text: `${info.winner ?? "nobody"}` }),
                `${sym}${kind}`));
  if (info.path.length) lines.push(el("div", { text: `task path: ${info.path.join(" › ")}` }));
  if (trial.traced) {
    lines.push(el("div", { text: `active: ${info.active.join(", ") || "none"}` }));
    const sup = info.suppressed.map(([b, by, how]) => `${b} (${how} by ${by})`);
    lines.push(el("div", { text: `suppressed: ${sup.join(", ") || "none"}` }));
  } else {
    lines.push(el("div", { text: "active / suppressed: not recorded in this run" }));
  }
  for (const c of info.choices) lines.push(el("div", { text: `choice: ${choiceText(c)}` }));
  for (const ev of info.events) lines.push(el("div", { text: `event: ${ev}` }));
  return lines;
}
