// panels.js -- the learned structures that plugins contribute (ethogram_view_panels):
// collapsible trees and heat maps with a slider over checkpoints, line charts, tables and
// text.
"use strict";

const OPEN_DEPTH = 3;   // tree levels shown unfolded

/** A tree node as nested <details> (a leaf as a plain line). */
function treeNode(node, depth) {
  const label = [el("span", { class: "label", text: node.label })];
  if (node.detail) label.push(el("span", { class: "detail", text: node.detail }));
  const children = node.children || [];
  if (!children.length) return el("div", { class: "leaf" }, ...label);
  const details = el("details", { open: depth < OPEN_DEPTH }, el("summary", {}, ...label));
  for (const child of children) details.append(treeNode(child, depth + 1));
  return details;
}

/** A slider over a panel's versions (one per checkpoint), calling show(i); starts at the last. */
function versionSlider(body, versions, show) {
  const caption = el("span", { class: "readout" });
  const pick = (i) => { caption.textContent = versions[i] ? versions[i].label : ""; show(i); };
  if (versions.length > 1) {
    const slider = el("input", { type: "range", min: 0, max: versions.length - 1, step: 1,
                                 value: versions.length - 1, class: "version",
                                 "aria-label": "checkpoint" });
    slider.addEventListener("input", () => pick(Number(slider.value)));
    body.append(el("div", { class: "controls" }, el("label", {}, "checkpoint ", slider), caption));
  } else {
    body.append(el("div", { class: "controls" }, caption));
  }
  return pick;
}

function treePanel(body, panel) {
  const versions = panel.versions || [];
  const holder = el("div", { class: "tree" });
  const pick = versionSlider(body, versions, (i) => {
    const v = versions[i];
    holder.replaceChildren(...(v ? v.roots.map((r) => treeNode(r, 0)) : []));
    if (v && !v.roots.length) holder.append(el("div", { class: "note", text: "empty" }));
  });
  body.append(holder);
  pick(versions.length - 1);
}

/** A cell colour for value v on a scale symmetric about 0 up to `top`: red above, blue below. */
function heatColour(v, top) {
  if (v === null || v === undefined) return "#f4f4f4";
  const t = top > 0 ? Math.max(-1, Math.min(1, v / top)) : 0;
  const light = Math.round(100 - 45 * Math.abs(t));
  return t >= 0 ? `hsl(5, 75%, ${light}%)` : `hsl(215, 70%, ${light}%)`;
}

/** Rows x columns of numbers with a slider over versions; marked cells are outlined, and each
 * cell's title gives its value and its change since the previous version. */
function heatmapPanel(body, panel) {
  const versions = panel.versions || [];
  let top = 0;
  for (const v of versions) for (const row of v.values) for (const x of row) {
    if (x !== null && Math.abs(x) > top) top = Math.abs(x);
  }
  const holder = el("div", { class: "heatmap" });
  const pick = versionSlider(body, versions, (i) => {
    const v = versions[i];
    if (!v) return holder.replaceChildren();
    const marked = new Set((v.marks || []).map(([r, c]) => `${r},${c}`));
    const before = new Map();
    const prev = versions[i - 1];
    if (prev) {
      prev.rows.forEach((r, ri) => prev.columns.forEach((c, ci) =>
        before.set(`${r}\u0000${c}`, prev.values[ri][ci])));
    }
    const head = el("tr", {}, el("th", { text: panel.corner || "" }),
                    ...v.columns.map((c) => el("th", { text: c })));
    const rows = v.rows.map((r, ri) => el("tr", {}, el("th", { text: r }),
      ...v.columns.map((c, ci) => {
        const x = v.values[ri][ci];
        const was = before.get(`${r}\u0000${c}`);
        const change = prev ? (was === undefined ? "; new since the previous checkpoint"
          : `; change since the previous checkpoint ${fmt(x === null || was === null ? null
                                                           : x - was)}`) : "";
        const text = v.text ? v.text[ri][ci] : fmt(x);
        return el("td", { class: marked.has(`${ri},${ci}`) ? "mark" : null,
                          style: `background:${heatColour(x, top)}`,
                          title: `${r} / ${c}: ${fmt(x)}${change}` }, text);
      })));
    holder.replaceChildren(el("table", {}, el("thead", {}, head), el("tbody", {}, ...rows)));
    if (!v.rows.length) holder.append(el("div", { class: "note", text: "empty" }));
  });
  body.append(holder);
  pick(versions.length - 1);
}

function seriesPanel(body, panel) {
  const colours = new Colours([]);
  const box = el("div", { class: "chart" });
  body.append(box);
  lineChart(box, {
    lines: panel.lines.map((l) => ({ ...l, color: colours.get(l.label), width: 1.6,
                                     readout: true, dots: l.x.length < 60 })),
    xLabel: panel.x || "", yLabel: panel.y || "", height: 260,
  });
  const legend = el("div", { class: "legend" });
  for (const l of panel.lines) {
    legend.append(el("span", {}, el("span", { class: "swatch",
                                              style: `background:${colours.get(l.label)}` }),
                     l.label, " "));
  }
  body.append(legend);
}

function tablePanel(body, panel) {
  const head = el("tr", {}, ...panel.columns.map((c) => el("th", { text: c })));
  const rows = panel.rows.map((r) => el("tr", {}, ...r.map((v) =>
    el("td", { text: typeof v === "number" ? fmt(v) : v ?? "" }))));
  body.append(el("table", {}, el("thead", {}, head), el("tbody", {}, ...rows)));
}

/** Render every panel into `container`. */
function renderPanels(container, panels) {
  container.replaceChildren();
  for (const panel of panels) {
    const body = el("div", { class: "panel", "data-kind": panel.kind },
                    el("h3", {}, panel.title, " ",
                       el("span", { class: "plugin", text: `(${panel.plugin})` })));
    if (panel.note) body.append(el("p", { class: "note", text: panel.note }));
    if (panel.kind === "tree") treePanel(body, panel);
    else if (panel.kind === "series") seriesPanel(body, panel);
    else if (panel.kind === "table") tablePanel(body, panel);
    else if (panel.kind === "heatmap") heatmapPanel(body, panel);
    else body.append(el("pre", { text: panel.text }));
    container.append(body);
  }
}
