// arena.js -- one recorded frame on a canvas: the scene's static shapes, blocks, robots,
// their labels and (optionally) their range rays, cast here against what is drawn.
"use strict";

/** Draws frames of one trial on a canvas, in metres (y up). */
class ArenaView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.trial = null;
  }

  /** Use `trial` from now on (its layout fixes the scale). */
  setTrial(trial) {
    this.trial = trial;
    this.layout = trial.layout || this.fallbackLayout(trial);
    const [x0, y0, x1, y1] = this.layout.bounds;
    const width = Math.min(540, Math.max(360, this.canvas.parentElement.clientWidth * 0.5));
    const aspect = (y1 - y0) / (x1 - x0);
    this.canvas.width = Math.round(width);
    this.canvas.height = Math.round(width * aspect);
    this.scale = this.canvas.width / (x1 - x0);
    this.solid = this.layout.shapes.filter((s) => s.solid);
  }

  /** No drawing() from the scene: circles at the poses, in the box the poses span. */
  fallbackLayout(trial) {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (const flat of Object.values(trial.poses)) {
      for (let i = 0; i < flat.length; i += 3) {
        if (flat[i] === null) continue;
        x0 = Math.min(x0, flat[i]); x1 = Math.max(x1, flat[i]);
        y0 = Math.min(y0, flat[i + 1]); y1 = Math.max(y1, flat[i + 1]);
      }
    }
    if (!Number.isFinite(x0)) { x0 = 0; y0 = 0; x1 = 1; y1 = 1; }
    const m = 0.1 * Math.max(x1 - x0, y1 - y0, 0.5);
    const robots = {};
    for (const a of trial.agents) robots[a] = { radius: m / 3, rays: [], parts: [] };
    return { bounds: [x0 - m, y0 - m, x1 + m, y1 + m], background: "#eeeeee", shapes: [],
             robots, blocks: trial.blocks.map(() => ({ radius: m / 4, color: "#c8a000" })) };
  }

  px(x, y) {
    const [x0, , , y1] = this.layout.bounds;
    return [(x - x0) * this.scale, (y1 - y) * this.scale];
  }

  path(points, pose) {
    const ctx = this.ctx;
    ctx.beginPath();
    points.forEach(([a, b], i) => {
      let x = a, y = b;
      if (pose) {
        const c = Math.cos(pose[2]), s = Math.sin(pose[2]);
        x = pose[0] + c * a - s * b; y = pose[1] + s * a + c * b;
      }
      const [u, v] = this.px(x, y);
      if (i === 0) ctx.moveTo(u, v); else ctx.lineTo(u, v);
    });
    ctx.closePath();
  }

  circle(x, y, r) {
    const [u, v] = this.px(x, y);
    this.ctx.beginPath();
    this.ctx.arc(u, v, Math.max(1.5, r * this.scale), 0, 2 * Math.PI);
  }

  pose(flat, frame) {
    const i = 3 * frame;
    return flat[i] === null || flat[i] === undefined ? null : [flat[i], flat[i + 1], flat[i + 2]];
  }

  /** Draw frame `frame` (an index into trial.frames). */
  draw(frame, opts) {
    const ctx = this.ctx, t = this.trial, L = this.layout;
    ctx.fillStyle = L.background || "#333";
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    for (const s of L.shapes) {
      ctx.fillStyle = s.fill;
      if (s.polygon) this.path(s.polygon); else this.circle(...s.circle);
      ctx.fill();
    }
    const blockPoses = t.blocks.map((flat) => this.pose(flat, frame));
    blockPoses.forEach((p, j) => {
      if (!p) return;
      const b = L.blocks[j] || { radius: 0.03, color: "#c8a000" };
      ctx.fillStyle = b.color; ctx.strokeStyle = "#141414"; ctx.lineWidth = 1;
      if (b.polygon) this.path(b.polygon, p); else this.circle(p[0], p[1], b.radius);
      ctx.fill(); ctx.stroke();
    });
    const robotPoses = {};
    for (const a of t.agents) robotPoses[a] = this.pose(t.poses[a], frame);
    if (opts.rays) this.drawRays(robotPoses, blockPoses);
    for (const a of t.agents) {
      const p = robotPoses[a];
      if (p) this.drawRobot(a, p, t.touching[a][frame] === "1", opts.colours.robot(a));
    }
    if (opts.labels) {
      for (const a of t.agents) {
        const p = robotPoses[a];
        if (p) this.drawLabel(a, p, opts.labelOf(a));
      }
    }
    ctx.fillStyle = "#f0f0f0"; ctx.font = "12px system-ui, sans-serif";
    ctx.textBaseline = "top";
    ctx.fillText(`t = ${(t.frames[frame] * t.period).toFixed(1)} s`, 5, 4);
  }

  drawRobot(agent, p, touching, fallback) {
    const ctx = this.ctx;
    const r = this.layout.robots[agent] || { radius: 0.05, parts: [] };
    const outline = touching ? "#dc1e1e" : "#141414";
    ctx.fillStyle = outline;
    for (const part of r.parts || []) { this.path(part, p); ctx.fill(); }
    ctx.fillStyle = r.color || fallback;
    ctx.strokeStyle = outline; ctx.lineWidth = 2;
    if (r.footprint) this.path(r.footprint, p); else this.circle(p[0], p[1], r.radius);
    ctx.fill(); ctx.stroke();
    const [u, v] = this.px(p[0], p[1]);
    const [tu, tv] = this.px(p[0] + r.radius * Math.cos(p[2]), p[1] + r.radius * Math.sin(p[2]));
    ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(u, v); ctx.lineTo(tu, tv); ctx.stroke();
  }

  /** "agent: behavior" in a white box beside the robot, kept inside the canvas. */
  drawLabel(agent, p, behavior) {
    const ctx = this.ctx;
    const r = (this.layout.robots[agent] || { radius: 0.05 }).radius;
    const label = behavior ? `${agent}: ${behavior}` : agent;
    ctx.font = "12px system-ui, sans-serif";
    const w = ctx.measureText(label).width + 6, h = 16;
    let [u, v] = this.px(p[0] + r, p[1] + r);
    u = Math.min(Math.max(0, u + 2), this.canvas.width - w);
    v = Math.min(Math.max(0, v - h), this.canvas.height - h);
    ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.strokeStyle = "#444"; ctx.lineWidth = 1;
    ctx.fillRect(u, v, w, h); ctx.strokeRect(u, v, w, h);
    ctx.fillStyle = "#141414"; ctx.textBaseline = "middle";
    ctx.fillText(label, u + 3, v + h / 2 + 0.5);
  }

  /** Range rays of every robot, cast against solid shapes, blocks and the other robots. */
  drawRays(robotPoses, blockPoses) {
    const ctx = this.ctx, L = this.layout;
    const polys = [], circles = [];
    for (const s of this.solid) {
      if (s.polygon) polys.push({ pts: s.polygon, owner: null });
      else circles.push({ c: s.circle, owner: null });
    }
    blockPoses.forEach((p, j) => {
      if (!p) return;
      const b = L.blocks[j] || {};
      if (b.polygon) polys.push({ pts: place(b.polygon, p), owner: null });
      else circles.push({ c: [p[0], p[1], b.radius || 0.03], owner: null });
    });
    for (const [a, p] of Object.entries(robotPoses)) {
      if (!p) continue;
      const r = L.robots[a] || { radius: 0.05 };
      if (r.footprint) polys.push({ pts: place(r.footprint, p), owner: a });
      else circles.push({ c: [p[0], p[1], r.radius], owner: a });
    }
    ctx.strokeStyle = "rgba(255,60,60,0.9)"; ctx.lineWidth = 1;
    for (const [a, p] of Object.entries(robotPoses)) {
      if (!p) continue;
      const c = Math.cos(p[2]), s = Math.sin(p[2]);
      for (const [lx, ly, la, range] of (L.robots[a] || {}).rays || []) {
        const ox = p[0] + c * lx - s * ly, oy = p[1] + s * lx + c * ly;
        const dx = Math.cos(p[2] + la), dy = Math.sin(p[2] + la);
        const d = castRay(ox, oy, dx, dy, range, polys, circles, a);
        const [u0, v0] = this.px(ox, oy), [u1, v1] = this.px(ox + d * dx, oy + d * dy);
        ctx.beginPath(); ctx.moveTo(u0, v0); ctx.lineTo(u1, v1); ctx.stroke();
      }
    }
  }
}

/** Local points placed at a pose. */
function place(points, p) {
  const c = Math.cos(p[2]), s = Math.sin(p[2]);
  return points.map(([a, b]) => [p[0] + c * a - s * b, p[1] + s * a + c * b]);
}

/** Distance along a unit ray to the first polygon edge or circle (not of `self`), or range. */
function castRay(ox, oy, dx, dy, range, polys, circles, self) {
  let best = range;
  for (const { pts, owner } of polys) {
    if (owner === self) continue;
    for (let i = 0; i < pts.length; i++) {
      const [ax, ay] = pts[i], [bx, by] = pts[(i + 1) % pts.length];
      const ex = bx - ax, ey = by - ay;
      const den = dx * ey - dy * ex;
      if (Math.abs(den) < 1e-12) continue;
      const t = ((ax - ox) * ey - (ay - oy) * ex) / den;   // along the ray
      const u = ((ax - ox) * dy - (ay - oy) * dx) / den;   // along the edge
      if (t >= 0 && t < best && u >= 0 && u <= 1) best = t;
    }
  }
  for (const { c, owner } of circles) {
    if (owner === self) continue;
    const fx = ox - c[0], fy = oy - c[1];
    const b = fx * dx + fy * dy, q = fx * fx + fy * fy - c[2] * c[2];
    const disc = b * b - q;
    if (disc < 0) continue;
    const t = -b - Math.sqrt(disc);
    if (t >= 0 && t < best) best = t;
  }
  return best;
}
