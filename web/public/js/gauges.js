// Dial vacuum gauges, one per cup, like the analog gauges of the meat paper's
// figures: 0 to 100 kPa over a 270° arc, the hold level marked.

import { svg } from "./dom.js";

const kMaxKpa = 100;
const angleOf = (kpa) => -135 + (270 * Math.min(Math.max(kpa, 0), kMaxKpa)) / kMaxKpa;
const polar = (r, deg) => [75 + r * Math.sin((deg * Math.PI) / 180), 75 - r * Math.cos((deg * Math.PI) / 180)];

export class Gauge {
  constructor(container, label) {
    this.label = label;
    const ticks = [];
    for (let k = 0; k <= kMaxKpa; k += 10) {
      const [x0, y0] = polar(62, angleOf(k));
      const [x1, y1] = polar(k % 20 === 0 ? 52 : 56, angleOf(k));
      ticks.push(svg("line", { x1: x0, y1: y0, x2: x1, y2: y1, stroke: "#333", "stroke-width": k % 20 === 0 ? 2 : 1 }));
      if (k % 20 === 0) {
        const [tx, ty] = polar(43, angleOf(k));
        ticks.push(svg("text", { x: tx, y: ty + 3, "font-size": 9, "text-anchor": "middle", fill: "#333" }, k));
      }
    }
    this.holdMark = svg("path", { fill: "none", stroke: "#2e9e44", "stroke-width": 5 });
    this.needle = svg("line", { x1: 75, y1: 75, x2: 75, y2: 20, stroke: "#c0392b", "stroke-width": 3, "stroke-linecap": "round" });
    this.value = svg("text", { x: 75, y: 128, "font-size": 16, "text-anchor": "middle", "font-weight": 700 }, "–");
    this.node = svg(
      "svg",
      { viewBox: "0 0 150 150", role: "img", "aria-label": `${label}: no reading` },
      svg("circle", { cx: 75, cy: 75, r: 68, fill: "#fbfbf8", stroke: "#444", "stroke-width": 3 }),
      this.holdMark,
      ticks,
      svg("text", { x: 75, y: 104, "font-size": 9, "text-anchor": "middle", fill: "#555" }, "kPa vacuum"),
      this.needle,
      svg("circle", { cx: 75, cy: 75, r: 5, fill: "#333" }),
      this.value,
    );
    const caption = document.createElement("div");
    caption.textContent = label;
    const wrapper = document.createElement("div");
    wrapper.className = "gauge";
    wrapper.append(this.node, caption);
    container.append(wrapper);
  }

  /// The hold level: the arc from it to the end of the dial is green.
  setHold(kpa) {
    const [x0, y0] = polar(66, angleOf(kpa));
    const [x1, y1] = polar(66, angleOf(kMaxKpa));
    const large = angleOf(kMaxKpa) - angleOf(kpa) > 180 ? 1 : 0;
    this.holdMark.setAttribute("d", `M ${x0} ${y0} A 66 66 0 ${large} 1 ${x1} ${y1}`);
  }

  set(kpa) {
    const [x, y] = polar(55, angleOf(kpa));
    this.needle.setAttribute("x2", x);
    this.needle.setAttribute("y2", y);
    this.value.textContent = kpa.toFixed(1);
    this.node.setAttribute("aria-label", `${this.label}: ${kpa.toFixed(1)} kPa`);
  }
}
