// The Statistics page's food section: the failure rate of picked products
// against their measured size deviation (GET /stats/food/size-deviation), as
// bars with each bin's counts, and the products rejected for their size in
// each bin beside them (those are no trials: the rate does not include them).

import { api } from "./api.js";
import { el, svg } from "./dom.js";

const pct = (rate) => (rate === null || rate === undefined ? "–" : `${(100 * rate).toFixed(1)} %`);
const binLabel = (b) => (b.hi === null ? `≥ ${(100 * b.lo).toFixed(0)} %` : `${(100 * b.lo).toFixed(0)}–${(100 * b.hi).toFixed(0)} %`);

function chart(bins) {
  const width = 640;
  const height = 220;
  const left = 50;
  const bottom = 40;
  const top = 20;
  const w = (width - left - 10) / bins.length;
  const most = Math.max(0.05, ...bins.map((b) => b.failure_rate ?? 0));
  const y = (rate) => top + (height - top - bottom) * (1 - rate / most);
  const bars = bins.map((b, i) => {
    const x = left + i * w;
    const rate = b.failure_rate ?? 0;
    return svg("g", { class: "deviation-bin", "data-trials": b.trials },
      svg("rect", { x: x + 2, y: y(rate), width: Math.max(1, w - 4), height: height - bottom - y(rate), fill: "#b3261e" },
        svg("title", {}, `${binLabel(b)}: ${b.failed} of ${b.trials} failed (${pct(b.failure_rate)}); ${b.rejected} rejected`)),
      svg("text", { x: x + w / 2, y: height - bottom + 14, "text-anchor": "middle", "font-size": 10 }, binLabel(b)),
      svg("text", { x: x + w / 2, y: height - bottom + 28, "text-anchor": "middle", "font-size": 10, fill: "#555" }, `n=${b.trials}`));
  });
  return svg("svg", { viewBox: `0 0 ${width} ${height}`, class: "bars", role: "img", id: "food-deviation-chart",
    "aria-label": "Failure rate against measured size deviation" },
    svg("text", { x: 4, y: top, "font-size": 11 }, pct(most)),
    svg("text", { x: 4, y: height - bottom, "font-size": 11 }, "0 %"),
    svg("line", { x1: left, y1: height - bottom, x2: width - 10, y2: height - bottom, stroke: "#555" }),
    bars);
}

export function foodDeviationSection() {
  const content = el("div");
  const card = el("section", { class: "card", "aria-labelledby": "food-deviation-title", id: "food-deviation" },
    el("h2", { id: "food-deviation-title" }, "Food: failure against size deviation"), content);
  const load = async () => {
    const stats = await api("GET", "/stats/food/size-deviation?bin_width=0.01&max=0.15");
    const bins = stats.bins;
    const any = bins.some((b) => b.trials > 0 || b.rejected > 0);
    card.hidden = !any;
    if (!any) return;
    content.replaceChildren(chart(bins),
      el("table", { "aria-label": "Failure by size deviation" },
        el("thead", {}, el("tr", {}, ["Size deviation", "Picked", "Failed (FL)", "Failure rate", "Rejected for size"]
          .map((h, i) => el("th", { class: i ? "num" : "" }, h)))),
        el("tbody", {}, bins.map((b) => el("tr", {}, el("td", {}, binLabel(b)), el("td", { class: "num" }, b.trials),
          el("td", { class: "num" }, b.failed), el("td", { class: "num" }, pct(b.failure_rate)),
          el("td", { class: "num" }, b.rejected))))),
      el("p", { class: "hint" }, "The deviation is the larger of the length's and the width's off the model, as the camera measured it. " +
        "Failed: no product on the presence sensor after the lift. Rejected products are not picked and not in the rate."));
  };
  return { card, load };
}
