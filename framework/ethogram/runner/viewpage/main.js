// main.js -- the page's state and controls: trial choice, playback, scrubbing, the robots
// table, the learning curves, and (when served by `ethogram view --serve`) live following.
"use strict";

const $ = (id) => document.getElementById(id);
const POLL_MS = 2000;   // how often a served page asks whether the run has new trials

const view = {
  data: JSON.parse($("view-data").textContent),
  trial: null,        // the trial shown
  frame: 0,           // index into trial.frames
  playing: false,
  arena: new ArenaView($("arena")),
  ribbons: null,
};
window.ethogramView = view;   // for the console, and for the page's browser tests

// --- colours ---------------------------------------------------------------------------------

function makeColours(data) {
  const names = new Set();
  for (const t of data.trials) {
    for (const d of t.decisions) if (d.winner !== null) names.add(d.winner);
    for (const c of t.choices) if (c[3] !== "observe") names.add(c[3]);
  }
  const behaviours = new Colours([...names].sort());
  const eventNames = new Set();
  for (const t of data.trials) for (const e of t.events) eventNames.add(e[2]);
  const events = new Colours([]);
  [...eventNames].sort().forEach((n, i) => events.map.set(n, EVENT_PALETTE[i % EVENT_PALETTE.length]));
  const robots = new Colours([]);
  return { behaviours, events, robot: (a) => robots.get(a) };
}

// --- one frame -------------------------------------------------------------------------------

/** The decision index of `agent` in control cycle k (-1: unknown). */
function decisionAt(trial, agent, k) {
  const c = trial.control[agent];
  return c && k >= 0 && k < c.length ? c[k] : -1;
}

/** The behavior in control that led to frame `frame` (the cycle before the frame's count). */
function inControl(trial, frame, agent) {
  const k = trial.frames[frame] - 1;
  const d = decisionAt(trial, agent, k);
  if (d >= 0) return trial.decisions[d].winner;
  const label = (trial.labels[frame] || {})[agent];
  return label === undefined ? undefined : label;
}

function frameForCycle(trial, cycle) {
  let lo = 0, hi = trial.frames.length - 1;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (trial.frames[mid] < cycle) lo = mid + 1; else hi = mid;
  }
  return lo;
}

function robotsTable(trial, frame) {
  const body = $("robots").tBodies[0];
  const k = trial.frames[frame] - 1;
  const rows = trial.agents.map((a) => {
    const info = cycleInfo(trial, a, k);
    const behaviour = inControl(trial, frame, a);
    const last = trial.choices.filter((c) => c[1] === a && c[0] <= k).pop();
    const swatch = el("span", { class: "swatch",
                                style: `background:${view.colours.behaviours.get(behaviour)}` });
    const sup = info.suppressed.map(([b, by, how]) => `${b} (${how} by ${by})`).join(", ");
    return el("tr", { "data-agent": a },
      el("td", {}, el("span", { class: "swatch",
                                style: `background:${robotColour(trial, a)}` }), a),
      el("td", { class: "in-control", "data-behavior": behaviour ?? "" }, swatch,
         behaviour === undefined ? "–" : behaviour ?? "nobody"),
      el("td", { class: "active", text: trial.traced ? info.active.join(", ") : "not recorded" }),
      el("td", { class: "suppressed", text: trial.traced ? sup || "none" : "not recorded" }),
      el("td", { class: "choice", text: last ? `cycle ${last[0]}: ${choiceText(last)}` : "–" }));
  });
  body.replaceChildren(...rows);
}

function robotColour(trial, agent) {
  const r = trial.layout && trial.layout.robots[agent];
  return (r && r.color) || view.colours.robot(agent);
}

/** Show frame `frame` of the current trial everywhere. */
function seek(frame) {
  const t = view.trial;
  if (!t) return;
  view.frame = Math.max(0, Math.min(t.frames.length - 1, Math.round(frame)));
  $("scrub").value = String(view.frame);
  const c = t.frames[view.frame];
  $("cycle").textContent = `cycle ${c} of ${t.cycles} · t = ${(c * t.period).toFixed(1)} s`;
  view.arena.draw(view.frame, {
    rays: $("show-rays").checked, labels: $("show-labels").checked,
    colours: { robot: (a) => robotColour(t, a) },
    labelOf: (a) => inControl(t, view.frame, a),
  });
  view.ribbons.draw(c);
  robotsTable(t, view.frame);
}

// --- trials and playback ---------------------------------------------------------------------

function selectTrial(index, frame) {
  const t = view.data.trials[index];
  view.trial = t;
  $("trial-select").value = String(index);
  view.arena.setTrial(t);
  view.ribbons.setTrial(t, view.colours.behaviours, view.colours.events);
  $("scrub").max = String(Math.max(0, t.frames.length - 1));
  legend(t);
  seek(frame || 0);
}

function legend(t) {
  const used = new Set();
  for (const a of t.agents) for (const d of t.control[a]) if (d >= 0) used.add(t.decisions[d].winner);
  const items = [...used].sort((a, b) => String(a).localeCompare(String(b))).map((b) =>
    el("span", {}, el("span", { class: "swatch",
                                style: `background:${b === null ? "#ddd" : view.colours.behaviours.get(b)}` }),
       b === null ? "nobody" : b));
  const events = [...new Set(t.events.map((e) => e[2]))].sort().map((n) =>
    el("span", {}, el("span", { class: "swatch", style: `background:${view.colours.events.get(n)}` }),
       `event: ${n}`));
  $("legend").replaceChildren(...items, ...events,
                              el("span", { text: "▼ learner choice (colour: option)" }));
}

function play(on) {
  view.playing = on && !!view.trial;
  $("play").textContent = view.playing ? "❚❚ pause" : "▶ play";
  if (!view.playing) return;
  const t = view.trial;
  if (view.frame >= t.frames.length - 1) seek(0);
  let last = performance.now(), clock = t.frames[view.frame] * t.period;
  const tick = (now) => {
    if (!view.playing || view.trial !== t) return;
    clock += (now - last) / 1000 * Number($("speed").value);
    last = now;
    let f = view.frame;
    while (f < t.frames.length - 1 && t.frames[f + 1] * t.period <= clock) f += 1;
    if (f !== view.frame) seek(f);
    if (f >= t.frames.length - 1) { play(false); return; }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

// --- learning curves -------------------------------------------------------------------------

function drawCurves() {
  const m = view.data.metrics;
  const name = $("metric").value;
  const col = m.names.indexOf(name);
  if (col < 0) { $("curves").replaceChildren(el("p", { class: "note", text: "no metric yet" })); return; }
  const w = Math.max(1, Number($("window").value) || 1);
  const bySeed = new Map();
  for (const row of m.rows) {
    if (!bySeed.has(row[0])) bySeed.set(row[0], new Map());
    bySeed.get(row[0]).set(row[1], row[2 + col]);
  }
  const trials = [...new Set(m.rows.map((r) => r[1]))].sort((a, b) => a - b);
  const seedColours = new Colours([]);
  const lines = [], smoothed = [];
  for (const [seed, values] of bySeed) {
    const raw = trials.map((t) => (values.has(t) ? values.get(t) : null));
    const smooth = rolling(raw, w);
    smoothed.push(smooth);
    if ($("show-raw").checked) {
      lines.push({ label: `seed ${seed} raw`, x: trials, y: raw, color: seedColours.get(seed),
                   width: 0, opacity: 0.45, dots: true });
    }
    if ($("show-seeds").checked && bySeed.size > 1) {
      lines.push({ label: `seed ${seed}`, x: trials, y: smooth, color: seedColours.get(seed),
                   width: 1, opacity: 0.55, readout: true });
    }
  }
  const meanLine = trials.map((_t, i) => mean(smoothed.map((s) => s[i])));
  lines.push({ label: bySeed.size > 1 ? `mean of ${bySeed.size} seeds` : `seed ${[...bySeed.keys()][0]}`,
               x: trials, y: meanLine.map((v) => (Number.isFinite(v) ? v : null)),
               color: "#1d1d1f", width: 2.4, readout: true });
  const marks = view.data.trials.map((t, i) => ({
    x: t.trial, title: `seed ${t.seed}, trial ${t.trial} is recorded: click to play it`,
    onClick: () => { selectTrial(i); $("playback-section").scrollIntoView({ behavior: "smooth" }); },
  }));
  lineChart($("curves"), {
    lines, marks, changes: view.data.schedule, height: 300,
    xLabel: "trial", yLabel: w > 1 ? `${name} (mean of the last ${w} trials)` : name,
  });
}

// --- the page --------------------------------------------------------------------------------

function render(keep) {
  const d = view.data;
  view.colours = makeColours(d);
  $("run-name").textContent = d.run.name;
  const seeds = d.run.seeds.length;
  const done = d.run.done, total = seeds * (d.run.trials || 0);
  $("run-info").textContent = [d.run.description, d.run.scene && `scene ${d.run.scene}`,
    `${seeds} seed${seeds === 1 ? "" : "s"} × ${d.run.trials} trials`,
    done < total ? `${done} of ${total} trials done` : `${done} trials`]
    .filter((s) => s).join(" · ");
  $("live").hidden = !d.live;
  const select = $("trial-select");
  select.replaceChildren(...d.trials.map((t, i) =>
    el("option", { value: i, text: `seed ${t.seed}, trial ${t.trial} (${t.cycles} cycles)` })));
  $("no-trials").hidden = d.trials.length > 0;
  $("player").hidden = d.trials.length === 0;
  $("ethogram-section").hidden = d.trials.length === 0;
  if (d.trials.length) {
    let index = 0, frame = 0;
    if (keep) {
      const found = d.trials.findIndex((t) => t.seed === keep.seed && t.trial === keep.trial);
      if (found >= 0) { index = found; frame = keep.frame; }
    }
    selectTrial(index, frame);
  }
  const metric = $("metric");
  const previous = metric.value;
  metric.replaceChildren(...d.metrics.names.map((n) => el("option", { value: n, text: n })));
  const preferred = [previous, "reward", "events.delivered", d.metrics.names[0]];
  metric.value = preferred.find((n) => d.metrics.names.includes(n)) || "";
  drawCurves();
  renderPanels($("panels"), d.panels);
  $("no-panels").hidden = d.panels.length > 0;
}

function wire() {
  view.ribbons = new Ribbons($("ribbons"), $("tooltip"), (cycle) => {
    play(false);
    seek(frameForCycle(view.trial, cycle));
  });
  $("trial-select").addEventListener("change", (e) => { play(false); selectTrial(Number(e.target.value)); });
  $("scrub").addEventListener("input", (e) => seek(Number(e.target.value)));
  $("play").addEventListener("click", () => play(!view.playing));
  for (const id of ["show-rays", "show-labels"]) $(id).addEventListener("change", () => seek(view.frame));
  for (const id of ["metric", "window", "show-raw", "show-seeds"]) {
    $(id).addEventListener("input", drawCurves);
  }
  document.addEventListener("keydown", (e) => {
    const tag = (e.target.tagName || "").toLowerCase();
    if (e.key === " " && !["input", "select", "button", "textarea"].includes(tag)) {
      e.preventDefault(); play(!view.playing);
    }
  });
}

/** Served by `ethogram view --serve`: reload the data when the run directory changes. */
function follow() {
  const poll = async () => {
    try {
      const stamp = await (await fetch("stamp", { cache: "no-store" })).text();
      if (stamp !== view.data.stamp) {
        const fresh = await (await fetch("data.json", { cache: "no-store" })).json();
        const t = view.trial;
        const keep = t && { seed: t.seed, trial: t.trial, frame: view.frame };
        const wasPlaying = view.playing;
        play(false);
        view.data = fresh;
        render(keep);
        if (wasPlaying) play(true);
      }
    } catch (err) {
      $("live").textContent = "● live (server not answering)";
    }
    setTimeout(poll, POLL_MS);
  };
  setTimeout(poll, POLL_MS);
}

wire();
render(null);
if (view.data.live && location.protocol.startsWith("http")) follow();
window.ethogramReady = performance.now();
document.body.dataset.ready = "1";
