// The food cell's live display on the Run page: the latest camera frame with
// the binary overlay (the server's PNG: the pixels within the grey bounds
// tinted), and over it each product's inertia vector and grasp vector as the
// finder measured them, the grasp ring and the three fingers where the
// executed grasp closed them; beside it the imbalance force and moment of the
// current grasp, the fingers' deviations, products per minute and the reject
// and miss counts (the store's, so they survive a restart).
// Image pixels: x right, y down, as the vision command's angles.

import { api } from "./api.js";
import { el, fmt, svg } from "./dom.js";

const kVectorPx = 45;     // drawn length of a unit vector
const kRefreshMs = 400;   // at most this often: a fast cell must not flood the page

const rad = (deg) => deg * Math.PI / 180;
const tip = ([x, y], deg, length = kVectorPx) => [x + Math.cos(rad(deg)) * length, y + Math.sin(rad(deg)) * length];

function arrow(from, deg, cls, colour) {
  const [x2, y2] = tip(from, deg);
  return svg("line", { class: cls, x1: from[0], y1: from[1], x2, y2, stroke: colour, "stroke-width": 2.5,
    "marker-end": `url(#${cls}-head)` });
}

function head(id, colour) {
  return svg("marker", { id, viewBox: "0 0 10 10", refX: 8, refY: 5, markerWidth: 5, markerHeight: 5, orient: "auto" },
    svg("path", { d: "M0,0 L10,5 L0,10 z", fill: colour }));
}

/// The SVG over the frame: `frame` is GET /cell/food's `frame`.
export function foodOverlay(frame) {
  if (!frame) {
    return svg("svg", { viewBox: "0 0 200 60", role: "img", "aria-label": "No product captured yet", id: "food-overlay" },
      svg("text", { x: 100, y: 35, "text-anchor": "middle", "font-size": 14 }, "No product captured yet"));
  }
  const found = frame.products.map((p, i) => svg("g", { class: "found-product", "data-index": i },
    svg("circle", { cx: p.centroid_px[0], cy: p.centroid_px[1], r: 3, fill: "#1f5fbf" }),
    arrow(p.centroid_px, p.axis_deg, "inertia-vector", "#1f5fbf"),
    arrow(p.grasp_px, p.grasp_deg, "grasp-vector", "#b35c00")));
  const c = frame.current;
  const g = c.grasp;
  const ring = g ? svg("g", { class: "grasp-ring" },
    svg("circle", { cx: g.centre_px[0], cy: g.centre_px[1], r: c.ring_outer_px, fill: "none", stroke: "#999", "stroke-dasharray": "3 3" }),
    svg("circle", { cx: g.centre_px[0], cy: g.centre_px[1], r: c.ring_radius_px, fill: "none", stroke: "#6b3fa0", "stroke-width": 1.5 }),
    svg("circle", { cx: g.centre_px[0], cy: g.centre_px[1], r: c.ring_inner_px, fill: "none", stroke: "#999", "stroke-dasharray": "3 3" }),
    g.fingers.map((f, i) => svg("circle", { class: `finger${f.in_ring && f.in_cone ? "" : " off"}`, "data-finger": i + 1,
      cx: f.point_px[0], cy: f.point_px[1], r: 5, fill: f.in_ring && f.in_cone ? "#1e7b34" : "#b3261e", stroke: "#fff" },
    svg("title", {}, `finger ${i + 1}: d_r ${fmt(f.d_r_mm, 1)} mm, dθc ${fmt(f.dtheta_c_deg, 1)}°`)))) : null;
  const label = `Camera frame: ${frame.products.length} product${frame.products.length === 1 ? "" : "s"} found` +
    (frame.thresholds ? `, grey ${frame.thresholds[0]}–${frame.thresholds[1]}` : "");
  return svg("svg", { viewBox: `0 0 ${frame.cols} ${frame.rows}`, role: "img", "aria-label": label, id: "food-overlay" },
    svg("defs", {}, head("inertia-vector-head", "#1f5fbf"), head("grasp-vector-head", "#b35c00")),
    found, ring);
}

export class FoodLive {
  constructor() {
    this.image = el("img", { id: "food-frame", alt: "The latest camera frame with the binary overlay" });
    this.overlay = el("div", { class: "food-overlay" });
    this.main = el("section", { class: "card", "aria-labelledby": "camera-title" },
      el("h2", { id: "camera-title" }, "Camera, binary overlay"),
      el("div", { class: "food-frame" }, this.image, this.overlay),
      el("p", { class: "hint" }, el("span", { class: "legend-swatch swatch-inertia" }), "inertia vector V_I ",
        el("span", { class: "legend-swatch swatch-grasp" }), "grasp vector V_g ",
        el("span", { class: "legend-swatch swatch-ring" }), "grasp ring r0 ",
        el("span", { class: "legend-swatch swatch-finger" }), "fingers"));
    this.facts = el("dl", { class: "facts", id: "food-facts" });
    this.fingers = el("tbody");
    this.side = el("section", { class: "card", "aria-labelledby": "grasp-title" },
      el("h2", { id: "grasp-title" }, "Current grasp"), this.facts,
      el("table", { "aria-label": "Fingers of the current grasp" },
        el("thead", {}, el("tr", {}, ["Finger", "Reach (mm)", "d_r (mm)", "dθc (°)"].map((h) => el("th", {}, h)))),
        this.fingers));
    this.timer = null;
    this.pending = false;
    this.shownProduct = null;
    this.poll = setInterval(() => this.refresh(), 2000);
    this.refresh();
  }

  static topics = ["food"];

  static describe(row) {
    const f = row.recipe.food;
    const handling = f.handling === "two" ? "two by two" : "one by one";
    return `${f.product} on the belt, ${handling}, ${f.level ?? "operational"} level, ` +
      `${f.grasp ?? "fixed"} grasp; reject beyond ${fmt(100 * (f.reject_size_deviation ?? 0), 0)} % size, risk over ${fmt(f.risk_limit, 2)}`;
  }

  setRecipe() {}

  /// GET /cell/food, at most once per kRefreshMs, never overlapping.
  schedule() {
    if (this.timer) return;
    this.timer = setTimeout(() => {
      this.timer = null;
      this.refresh();
    }, kRefreshMs);
  }

  async refresh() {
    if (this.pending) return this.schedule();
    this.pending = true;
    try {
      this.draw(await api("GET", "/cell/food"));
    } catch {
      // the stream's banner tells of a lost connection
    } finally {
      this.pending = false;
    }
  }

  draw(live) {
    const frame = live.frame;
    const counts = live.counts;
    if (frame && frame.current.product !== this.shownProduct) {
      this.shownProduct = frame.current.product;
      this.image.src = `/api/v1/cell/food/frame.png?product=${frame.current.product}`;
    }
    this.overlay.replaceChildren(foodOverlay(frame));
    const g = frame?.current.grasp;
    const rows = {
      "Products/min": el("output", { id: "food-per-min" }, fmt(live.products_per_min, 1)),
      Picked: el("output", { id: "food-picked" }, `${counts.trials} (S ${counts.S}, FL ${counts.FL})`),
      Rejected: el("output", { id: "food-rejected" }, `${counts.rejected} (size ${counts.rejected_size}, infeasible ${counts.rejected_infeasible ?? 0}, risk ${counts.rejected_risk})`),
      Missed: el("output", { id: "food-missed" }, String(counts.missed)),
      Product: frame ? `#${frame.current.product}: ${frame.current.fate.replace("_", " ")}, size ${fmt(100 * frame.current.size_deviation, 1)} % off` : "–",
      "Imbalance F": el("output", { id: "food-force" }, g ? `(${fmt(g.force_n[0], 2)}, ${fmt(g.force_n[1], 2)}) N, |F| ${fmt(Math.hypot(...g.force_n), 2)} N` : "–"),
      "Moment M": el("output", { id: "food-moment" }, g ? `${fmt(g.moment_nm * 1000, 1)} N·mm` : "–"),
      Risk: g ? fmt(g.risk_index, 2) : "–",
      Presence: g ? `${g.presence ? "held" : "not held"} (${g.end.replace(/_/g, " ")})` : "–",
    };
    this.facts.replaceChildren(...Object.entries(rows).flatMap(([k, v]) => [el("dt", {}, k), el("dd", {}, v)]));
    this.fingers.replaceChildren(...(g ? g.fingers : []).map((f, i) => el("tr", {},
      el("td", {}, i + 1), el("td", { class: "num" }, fmt(f.reach_mm, 1)), el("td", { class: "num" }, fmt(f.d_r_mm, 1)),
      el("td", { class: "num" }, fmt(f.dtheta_c_deg, 1)))));
  }

  handlers() {
    return { food: () => this.schedule() };
  }

  destroy() {
    clearInterval(this.poll);
    if (this.timer) clearTimeout(this.timer);
  }
}

/// A stored food trial's section (GET /trials/{id}'s `food`), for the Trials page.
export function foodTrialDetail(f) {
  const vec = (v) => `(${fmt(v.origin_m[0] * 1000, 1)}, ${fmt(v.origin_m[1] * 1000, 1)}) mm at ${fmt(v.angle_rad * 180 / Math.PI, 1)}°`;
  const rows = {
    Product: `${f.product} #${f.product_index}`,
    "Size deviation": `${fmt(100 * f.size_deviation, 1)} %`,
    "Inertia vector V_I": vec(f.inertia),
    "Grasp vector, planned": vec(f.grasp_planned),
    "Grasp, executed": vec(f.grasp_executed),
    "Imbalance F": `(${fmt(f.force_n[0], 2)}, ${fmt(f.force_n[1], 2)}) N`,
    "Moment M": `${fmt(f.moment_nm * 1000, 1)} N·mm`,
    Risk: fmt(f.risk_index, 2),
    Presence: `${f.presence ? "held" : "not held"} (${f.end.replace(/_/g, " ")})${f.reason ? `: ${f.reason}` : ""}`,
    "Grey bounds": f.thresholds ? `${f.thresholds[0]}–${f.thresholds[1]}` : "– (frame not rendered)",
  };
  return el("div", { id: "trial-food" },
    el("dl", { class: "facts" }, Object.entries(rows).flatMap(([k, v]) => [el("dt", {}, k), el("dd", {}, v)])),
    el("table", { "aria-label": "Fingers" },
      el("thead", {}, el("tr", {}, ["Finger", "Reach (mm)", "d_r (mm)", "dθc (°)"].map((h) => el("th", {}, h)))),
      el("tbody", {}, f.fingers.map((k, i) => el("tr", {}, el("td", {}, i + 1), el("td", { class: "num" }, fmt(k.reach_m * 1000, 1)),
        el("td", { class: "num" }, fmt(k.d_r_m * 1000, 1)), el("td", { class: "num" }, fmt(k.dtheta_c_rad * 180 / Math.PI, 1)))))));
}
