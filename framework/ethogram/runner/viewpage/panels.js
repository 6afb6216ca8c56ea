// panels.js -- the learned structures that plugins contribute (ethogram_view_panels):
// collapsible trees with a slider over checkpoints, line charts, tables and text.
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

function treePanel(body, panel) {
  const versions = panel.versions || [];
  const holder = el("div", { class: "tree" });
  const caption = el("span", { class: "readout" });
  const show = (i) => {
    const v = versions[i];
    caption.textContent = v ? v.label : "";
    holder.replaceChildren(...(v ? v.roots.map((r) => treeNode(r, 0)) : []));
    if (v && !v.roots.length) holder.append(el("div", { class: "note", text: "empty" }));
  };
  if (versions.length > 1) {
    const slider = el("input", { type: "range", min: 0, max: versions.length - 1, step: 1,
                                 value: versions.length - 1, class: "version",
                                 "aria-label": "checkpoint" });
    slider.addEventListener("input", () => show(Number(slider.value)));
    body.append(el("div", { class: "controls" }, el("label", {}, "checkpoint ", slider), caption));
  } else {
    body.append(el("div", { class: "controls" }, caption));
  }
  body.append(holder);
  show(versions.length - 1);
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
    else body.append(el("pre", { text: panel.text }));
    container.append(body);
  }
}
