// chart.js -- a line chart in SVG with a hover readout: the learning curves and the
// learners' "series" panels.
"use strict";

/**
 * Draw a chart into `container` (its content is replaced).
 *
 * spec: {lines: [{label, x: [], y: [], color, width, opacity, readout}], xLabel, yLabel,
 *        changes: [x] (dashed verticals), marks: [{x, title, onClick}] (dots under the axis),
 *        width, height}
 */
function lineChart(container, spec) {
  const W = spec.width || 900, H = spec.height || 300;
  const M = { l: 58, r: 14, t: 10, b: spec.marks && spec.marks.length ? 52 : 40 };
  const lines = spec.lines.filter((l) => l.x.length);
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const l of lines) {
    l.x.forEach((x, i) => {
      const y = l.y[i];
      if (y === null || !Number.isFinite(y)) return;
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    });
  }
  const root = svg("svg", { viewBox: `0 0 ${W} ${H}`, role: "img" });
  const readout = el("div", { class: "readout-box" });
  container.replaceChildren(root, readout);
  if (!Number.isFinite(x0)) {
    svg("text", { x: W / 2, y: H / 2, "text-anchor": "middle", text: "no data yet" }, root);
    return root;
  }
  if (x1 === x0) { x0 -= 1; x1 += 1; }
  if (y1 === y0) { y0 -= 1; y1 += 1; }
  const pad = (y1 - y0) * 0.05;
  y0 -= pad; y1 += pad;
  const sx = (x) => M.l + (x - x0) / (x1 - x0) * (W - M.l - M.r);
  const sy = (y) => H - M.b - (y - y0) / (y1 - y0) * (H - M.t - M.b);
  for (const v of niceTicks(y0, y1, 5)) {
    svg("line", { class: "grid", x1: M.l, x2: W - M.r, y1: sy(v), y2: sy(v) }, root);
    svg("text", { x: M.l - 6, y: sy(v) + 4, "text-anchor": "end", text: fmt(v) }, root);
  }
  const integral = lines.every((l) => l.x.every((x) => Number.isInteger(x)));
  for (const v of niceTicks(x0, x1, 8).filter((t) => !integral || Number.isInteger(t))) {
    svg("line", { class: "axis", x1: sx(v), x2: sx(v), y1: H - M.b, y2: H - M.b + 4 }, root);
    svg("text", { x: sx(v), y: H - M.b + 16, "text-anchor": "middle", text: fmt(v) }, root);
  }
  svg("line", { class: "axis", x1: M.l, x2: W - M.r, y1: H - M.b, y2: H - M.b }, root);
  svg("line", { class: "axis", x1: M.l, x2: M.l, y1: M.t, y2: H - M.b }, root);
  svg("text", { x: (M.l + W - M.r) / 2, y: H - 4, "text-anchor": "middle",
                text: spec.xLabel || "" }, root);
  svg("text", { x: 12, y: (M.t + H - M.b) / 2, "text-anchor": "middle",
                transform: `rotate(-90 12 ${(M.t + H - M.b) / 2})`, text: spec.yLabel || "" },
      root);
  for (const c of spec.changes || []) {
    svg("line", { class: "change", x1: sx(c), x2: sx(c), y1: M.t, y2: H - M.b }, root);
  }
  for (const l of lines) {
    let d = "", pen = false;
    l.x.forEach((x, i) => {
      const y = l.y[i];
      if (y === null || !Number.isFinite(y)) { pen = false; return; }
      d += `${pen ? "L" : "M"}${sx(x).toFixed(1)},${sy(y).toFixed(1)}`;
      pen = true;
    });
    const path = svg("path", { d, fill: "none", stroke: l.color, "stroke-width": l.width || 1.5,
                               "stroke-opacity": l.opacity ?? 1 }, root);
    if (l.dots) {
      l.x.forEach((x, i) => {
        if (l.y[i] === null || !Number.isFinite(l.y[i])) return;
        svg("circle", { cx: sx(x), cy: sy(l.y[i]), r: 1.6, fill: l.color,
                        "fill-opacity": l.opacity ?? 1 }, root);
      });
    }
    svg("title", { text: l.label }, path);
  }
  for (const m of spec.marks || []) {
    const dot = svg("circle", { cx: sx(m.x), cy: H - M.b + 26, r: 4, fill: "#2b6cb0",
                                class: "mark", style: "cursor: pointer" }, root);
    svg("title", { text: m.title }, dot);
    if (m.onClick) dot.addEventListener("click", m.onClick);
  }
  const hoverLine = svg("line", { class: "hover-line", y1: M.t, y2: H - M.b, visibility: "hidden" },
                        root);
  const xs = [...new Set(lines.flatMap((l) => l.x))].sort((a, b) => a - b);
  root.addEventListener("mousemove", (e) => {
    const box = root.getBoundingClientRect();
    const x = x0 + ((e.clientX - box.left) * W / box.width - M.l) / (W - M.l - M.r) * (x1 - x0);
    let best = xs[0];
    for (const v of xs) if (Math.abs(v - x) < Math.abs(best - x)) best = v;
    hoverLine.setAttribute("x1", sx(best)); hoverLine.setAttribute("x2", sx(best));
    hoverLine.setAttribute("visibility", "visible");
    const parts = [];
    for (const l of lines) {
      if (!l.readout) continue;
      const i = l.x.indexOf(best);
      if (i >= 0) parts.push(`${l.label} ${fmt(l.y[i])}`);
    }
    readout.textContent = `${spec.xLabel || "x"} ${best}: ${parts.join(" · ")}`;
  });
  root.addEventListener("mouseleave", () => { hoverLine.setAttribute("visibility", "hidden"); });
  return root;
}
