// The Statistics page: the failure-rate table in the shape of the meat paper's
// Table I, per strategy and per recipe, with 95 % Wilson intervals, a stacked
// bar chart of the same, over a chosen range of days; for the food cell, the
// failure rate against the measured size deviation, in bins with their counts.

import { api } from "./api.js";
import { el, svg } from "./dom.js";
import { foodDeviationSection } from "./food_stats.js";
import { oeeSection } from "./oee_section.js";

const classes = [["FL", "#b3261e"], ["FM", "#b35c00"], ["FML", "#6b3fa0"]];
const pct = (rate) => `${(100 * rate).toFixed(1)} %`;
const interval = (c) => `${pct(c.ci95[0])} – ${pct(c.ci95[1])}`;

function table(label, groups) {
  return el("table", { "aria-label": label },
    el("thead", {}, el("tr", {}, el("th", {}, label.split(" by ")[1]), el("th", { class: "num" }, "Trials"),
      ["Total failure", "FL", "FM", "FML"].map((h) => el("th", { class: "num" }, h)))),
    el("tbody", {}, groups.map((g) => el("tr", {}, el("td", {}, g.group), el("td", { class: "num" }, g.trials),
      ["failure", "FL", "FM", "FML"].map((k) => el("td", { class: "num", title: `95 % interval ${interval(g[k])}` },
        `${g[k].count} (${pct(g[k].rate)})`, el("br"), el("span", { class: "hint" }, interval(g[k]))))))));
}

function bars(groups) {
  const rowHeight = 34;
  const width = 640;
  const left = 170;
  const scale = (width - left - 60) / Math.max(0.05, ...groups.map((g) => g.failure.rate));
  const rows = groups.map((g, i) => {
    let x = left;
    const y = 30 + i * rowHeight;
    const segments = classes.map(([k, colour]) => {
      const w = g[k].rate * scale;
      const rect = svg("rect", { x, y, width: Math.max(0, w), height: rowHeight - 10, fill: colour },
        svg("title", {}, `${g.group} ${k}: ${pct(g[k].rate)}`));
      x += w;
      return rect;
    });
    return [svg("text", { x: left - 8, y: y + 17, "text-anchor": "end", "font-size": 13 }, g.group), segments,
      svg("text", { x: x + 6, y: y + 17, "font-size": 13 }, pct(g.failure.rate))];
  });
  const legend = classes.map(([k, colour], i) => [svg("rect", { x: left + i * 90, y: 6, width: 12, height: 12, fill: colour }),
    svg("text", { x: left + i * 90 + 16, y: 17, "font-size": 13 }, k)]);
  return svg("svg", { viewBox: `0 0 ${width} ${40 + groups.length * rowHeight}`, class: "bars", role: "img",
    "aria-label": "Failure rates by class, stacked" }, legend, rows);
}

// Attempts per trial and success within 1, 2, 3 attempts (a regrasp recipe's
// success-versus-attempts curve); groups that never regrasped show 1 attempt.
function attemptsTable(label, groups) {
  const most = Math.max(1, ...groups.map((g) => (g.success_within || []).length));
  const ks = Array.from({ length: most }, (_, i) => i + 1);
  return el("table", { "aria-label": label },
    el("thead", {}, el("tr", {}, el("th", {}, label.split(" by ")[1]), el("th", { class: "num" }, "Mean attempts"),
      ks.map((k) => el("th", { class: "num" }, `Ended after ${k}`)),
      ks.map((k) => el("th", { class: "num" }, `Success within ${k}`)))),
    el("tbody", {}, groups.map((g) => el("tr", {}, el("td", {}, g.group),
      el("td", { class: "num" }, (g.mean_attempts ?? 1).toFixed(2)),
      ks.map((k) => el("td", { class: "num" }, g.attempts?.[String(k)] ?? 0)),
      ks.map((k) => {
        const s = (g.success_within || [])[k - 1] || (g.success_within || []).at(-1);
        return el("td", { class: "num", title: s ? `95 % interval ${interval(s)}` : "" }, s ? pct(s.rate) : "–");
      })))));
}

export async function renderStats(view) {
  const from = el("input", { id: "stats-from", type: "date" });
  const to = el("input", { id: "stats-to", type: "date" });
  const kind = el("select", { id: "stats-kind" }, ["", "meat", "pcb", "food"].map((k) => el("option", { value: k }, k || "any")));
  const content = el("div");
  view.append(el("section", { class: "card", "aria-labelledby": "stats-title" },
    el("h2", { id: "stats-title" }, "Failure rates (Table I)"),
    el("form", { class: "row", "aria-label": "Date range" },
      el("div", {}, el("label", { for: "stats-from" }, "From"), from),
      el("div", {}, el("label", { for: "stats-to" }, "To"), to),
      el("div", {}, el("label", { for: "stats-kind" }, "Cell"), kind)),
    content));
  const oee = oeeSection(() => ({ from: from.value, to: to.value }));
  const food = foodDeviationSection();
  view.append(food.card, oee.card);
  const load = async () => {
    const query = new URLSearchParams();
    if (from.value) query.set("from", from.value);
    if (to.value) query.set("to", to.value);
    if (kind.value) query.set("kind", kind.value);
    const [byKind, byStrategy, byRecipe] = await Promise.all([
      api("GET", `/stats?group_by=kind&${query}`),
      api("GET", `/stats?group_by=strategy&${query}`),
      api("GET", `/stats?group_by=recipe&${query}`),
    ]);
    content.replaceChildren(
      el("h2", {}, "By cell"), table("Failure rates by cell", byKind.groups),
      el("h2", {}, "By strategy"), table("Failure rates by strategy", byStrategy.groups), bars(byStrategy.groups),
      el("h2", {}, "By recipe"), table("Failure rates by recipe", byRecipe.groups), bars(byRecipe.groups),
      el("h2", {}, "Attempts by recipe"), attemptsTable("Attempts by recipe", byRecipe.groups),
      el("p", { class: "hint" }, "Counts with rates; below each, the 95 % Wilson interval. S is every cup holding through the place; " +
        "FL vacuum lost or never made in the lift; FM lost in the move to the belt; FML more than one object lifted."));
  };
  for (const control of [from, to, kind]) control.addEventListener("change", load);
  for (const control of [from, to]) control.addEventListener("change", oee.load);
  await Promise.all([load(), oee.load(), food.load()]);
}
