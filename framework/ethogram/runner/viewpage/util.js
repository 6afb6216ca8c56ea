// util.js -- DOM helpers, colours and number formatting shared by the page's scripts.
"use strict";

const SVG_NS = "http://www.w3.org/2000/svg";

/** An element with attributes and children (strings become text nodes). */
function el(tag, attrs, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k === "text") node.textContent = v;
    else if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
    else node.setAttribute(k, v === true ? "" : String(v));
  }
  for (const child of children) {
    if (child === null || child === undefined) continue;
    node.append(typeof child === "string" ? document.createTextNode(child) : child);
  }
  return node;
}

/** An SVG element with attributes. */
function svg(tag, attrs, parent) {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null) continue;
    if (k === "text") node.textContent = v;
    else node.setAttribute(k, String(v));
  }
  if (parent) parent.appendChild(node);
  return node;
}

// Categorical colours (Tableau 10, then a second, lighter ten) -- told apart on screen and
// in print; past twenty a colour is derived from the name.
const PALETTE = [
  "#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2", "#edc948", "#b07aa1", "#ff9da7",
  "#9c755f", "#bab0ac", "#a0cbe8", "#ffbe7d", "#8cd17d", "#ff9d9a", "#86bcb6", "#f1ce63",
  "#d4a6c8", "#fabfd2", "#d7b5a6", "#79706e",
];

// Scene events are ticks under the ribbons: dark colours, none of them in PALETTE.
const EVENT_PALETTE = ["#111111", "#b03a2e", "#1f3a93", "#1e8449", "#7d3c98", "#9a7d0a",
                       "#566573", "#d35400", "#117a65", "#6e2c00"];

/** One colour per name, stable for the whole page (names seen first get the first colours). */
class Colours {
  constructor(names) {
    this.map = new Map();
    for (const name of names) this.get(name);
  }
  get(name) {
    if (name === null || name === undefined) return "#ffffff";
    let c = this.map.get(name);
    if (c === undefined) {
      const i = this.map.size;
      if (i < PALETTE.length) c = PALETTE[i];
      else {
        let h = 0;
        for (const ch of String(name)) h = (h * 31 + ch.charCodeAt(0)) >>> 0;
        c = `hsl(${h % 360}, 55%, 55%)`;
      }
      this.map.set(name, c);
    }
    return c;
  }
}

/** A number as a person reads it: 3 significant digits, no trailing zeros. */
function fmt(x) {
  if (x === null || x === undefined || Number.isNaN(x)) return "–";
  if (Number.isInteger(x)) return String(x);
  const a = Math.abs(x);
  if (a >= 1000) return x.toFixed(0);
  if (a >= 100) return x.toFixed(1);
  if (a >= 1) return String(Number(x.toFixed(2)));
  return String(Number(x.toPrecision(3)));
}

/** Tick values for an axis from lo to hi: about n "nice" steps (1, 2, 5 x 10^k). */
function niceTicks(lo, hi, n) {
  if (!(hi > lo)) { hi = lo + 1; }
  const raw = (hi - lo) / Math.max(1, n);
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
    ticks.push(Number(v.toPrecision(12)));
  }
  return ticks;
}

/** The mean of the finite values of a list (NaN when there is none). */
function mean(values) {
  let s = 0, n = 0;
  for (const v of values) if (v !== null && Number.isFinite(v)) { s += v; n += 1; }
  return n ? s / n : NaN;
}

/** Trailing rolling mean over `w` points, skipping gaps (null). */
function rolling(values, w) {
  const out = new Array(values.length);
  let s = 0, n = 0;
  for (let i = 0; i < values.length; i++) {
    const v = values[i];
    if (v !== null && Number.isFinite(v)) { s += v; n += 1; }
    if (i >= w) {
      const old = values[i - w];
      if (old !== null && Number.isFinite(old)) { s -= old; n -= 1; }
    }
    out[i] = n ? s / n : null;
  }
  return out;
}
