// The plan's top view, drawn like `pickcell plan --svg`: the captured points,
// the edge model and the cups, in the plan's PCA plane, with a 100 mm bar.

import { svg } from "./dom.js";

/// Rotation matrix (rows) of a unit quaternion [w, x, y, z].
function rotation([w, x, y, z]) {
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
}

export function planTopView(plan, cloud) {
  const frame = plan.pca.frame;
  const R = rotation(frame.quaternion_wxyz);
  const t = frame.position_m;
  // p_pca = Rᵀ (p − t): x and y in the PCA plane, in mm.
  const toPlane = (p) => {
    const d = [p[0] - t[0], p[1] - t[1], p[2] - t[2]];
    return [1000 * (R[0][0] * d[0] + R[1][0] * d[1] + R[2][0] * d[2]), 1000 * (R[0][1] * d[0] + R[1][1] * d[1] + R[2][1] * d[2])];
  };
  const points = (cloud || []).map(toPlane);
  const edge = (plan.edge_m || []).map(toPlane);
  const rims = plan.cups.map((c) => c.rim_m.map(toPlane));
  const all = [...points, ...edge, ...rims.flat()];
  if (!all.length) return svg("svg", { viewBox: "0 0 10 10" });
  const xs = all.map((p) => p[0]);
  const ys = all.map((p) => p[1]);
  const margin = 40;
  const minX = Math.min(...xs) - margin, maxX = Math.max(...xs) + margin;
  const minY = Math.min(...ys) - margin, maxY = Math.max(...ys) + margin + 30;
  const X = (x) => x - minX;
  const Y = (y) => maxY - y; // SVG y grows downwards
  const poly = (pts) => pts.map(([x, y]) => `${X(x).toFixed(1)},${Y(y).toFixed(1)}`).join(" ");
  const width = maxX - minX, height = maxY - minY;
  return svg("svg", { viewBox: `0 0 ${width.toFixed(0)} ${height.toFixed(0)}`, role: "img",
      "aria-label": `Plan top view: ${plan.strategy}, ${points.length} points shown, ${rims.length} cups` },
    svg("rect", { width: "100%", height: "100%", fill: "#fff" }),
    svg("g", { fill: "#c0564b", "fill-opacity": 0.55 }, points.map(([x, y]) => svg("circle", { cx: X(x).toFixed(1), cy: Y(y).toFixed(1), r: 1.6 }))),
    edge.length ? svg("polygon", { points: poly(edge), fill: "none", stroke: "#222", "stroke-width": 1.5 }) : null,
    rims.map((rim) => svg("polygon", { points: poly(rim), fill: "#2f6fd6", "fill-opacity": 0.18, stroke: "#2f6fd6", "stroke-width": 3 })),
    svg("line", { x1: 20, y1: height - 20, x2: 120, y2: height - 20, stroke: "#000", "stroke-width": 4 }),
    svg("text", { x: 20, y: height - 28, "font-size": 16 }, "100 mm"),
    svg("text", { x: 20, y: 26, "font-size": 18 }, `${plan.strategy} — ${plan.points_used} points`));
}
