// The Trials page: the record filtered by date, cell kind, recipe, strategy
// and outcome, in pages; one trial's plan (or board and attempts), trace,
// analytics and classification; CSV.

import { api } from "./api.js";
import { attemptSummary, boardTopView } from "./board_view.js";
import { el, fmt, outcomeChip } from "./dom.js";
import { foodTrialDetail } from "./food_live.js";
import { planTopView } from "./plan_view.js";
import { TraceChart, chamberAxis, chamberSeries, chamberThresholds, recipeThresholds } from "./trace_chart.js";

const kStrategies = ["flat", "rolling", "haptic", "random", "adaptive", "belt-tracking"];

// A smart-cup trial: the board as captured with every attempt, the attempts'
// readings, and the chamber traces with the hold level and noise threshold.
function smartCupDetail(t) {
  const s = t.smart_cup;
  const traceBox = el("div", { id: "trial-trace" });
  const node = el("div", {},
    el("p", { id: "trial-jumps" }, el("strong", {}, "Jumps: "), String(s.jumps),
      s.first_attempt_success ? " (held at the first attempt)" : ""),
    el("div", { class: "grid" },
      el("div", {}, el("h2", {}, "Recorded chamber vacuum"), traceBox),
      el("div", {}, el("h2", {}, "Board, top view"),
        el("div", { class: "plan", id: "trial-board" }, boardTopView(s, s.attempts)))),
    el("h2", {}, "Attempts"),
    el("table", { "aria-label": "Attempts" },
      el("thead", {}, el("tr", {}, ["Attempt", "t (s)", "Chambers at grasp (Pa)", "Lifted mean (Pa)", "Direction", "Held"].map((h) => el("th", {}, h)))),
      el("tbody", {}, s.attempts.map((a) => {
        const row = attemptSummary(a);
        return el("tr", {}, el("td", { class: "num" }, row.attempt), el("td", { class: "num" }, fmt(a.t_s, 2)),
          el("td", { class: "num" }, row.grasp), el("td", { class: "num" }, row.lifted), el("td", {}, row.direction),
          el("td", {}, row.held));
      }))));
  const chart = new TraceChart(traceBox, { label: "Recorded chamber vacuum trace", height: 260, series: chamberSeries, axis: chamberAxis });
  chart.appendRows(s.chambers.t_s, s.chambers.vacuum_pa);
  chart.setPhases(t.events || []);
  chart.setThresholds(chamberThresholds(s));
  return { node, chart };
}

const kPage = 20;

// A regrasped trial: each attempt given up, what failed and what the next
// plan changed; the trace, plan and analytics below are the final attempt's.
function attemptsList(t) {
  const released = t.released_attempts || [];
  const attempts = t.attempts ?? 1;
  if (!released.length) return el("p", { id: "trial-attempts" }, el("strong", {}, "Attempts: "), String(attempts));
  return el("div", { id: "trial-attempts" },
    el("p", {}, el("strong", {}, "Attempts: "), `${attempts} (the outcome, trace and plan below are attempt ${attempts}'s)`),
    el("table", { "aria-label": "Attempts released" },
      el("thead", {}, el("tr", {}, ["Attempt", "Strategy", "Cups below hold", "Why released", "Next attempt"].map((h) => el("th", {}, h)))),
      el("tbody", {}, released.map((a) => el("tr", {}, el("td", { class: "num" }, a.attempt), el("td", {}, a.strategy),
        el("td", {}, a.failed_cups.map((c) => `cup ${c + 1} (${fmt(a.attach_vacuum_kpa[c])} kPa)`).join(", ")),
        el("td", {}, a.reason), el("td", {}, a.next_change || "a new capture, the same plan settings"))))));
}

export async function renderTrials(view, session, [selectedId]) {
  const { recipes } = await api("GET", "/recipes");
  const filter = { from: "", to: "", kind: "", recipe: "", strategy: "", outcome: "" };
  const pageStarts = [null]; // keyset: the `before` of each page seen
  let page = 0;

  const input = (id, label, node) => el("div", {}, el("label", { for: id }, label), node);
  const from = el("input", { id: "filter-from", type: "date" });
  const to = el("input", { id: "filter-to", type: "date" });
  const kind = el("select", { id: "filter-kind" }, ["", "meat", "pcb", "food"].map((s) => el("option", { value: s }, s || "any")));
  const recipe = el("select", { id: "filter-recipe" }, el("option", { value: "" }, "any"),
    recipes.map((r) => el("option", { value: r.name }, r.name)));
  const strategy = el("select", { id: "filter-strategy" }, ["", ...kStrategies].map((s) => el("option", { value: s }, s || "any")));
  const outcome = el("select", { id: "filter-outcome" }, ["", "S", "FL", "FM", "FML", "aborted"].map((s) => el("option", { value: s }, s || "any")));
  const body = el("tbody");
  const previous = el("button", { type: "button" }, "Previous page");
  const next = el("button", { type: "button" }, "Next page");
  const where = el("span", { class: "hint", role: "status" });
  const csv = el("a", { href: "/api/v1/trials.csv", download: "trials.csv" }, "Download CSV");
  const detail = el("div");

  view.append(
    el("section", { class: "card", "aria-labelledby": "trials-title" },
      el("h2", { id: "trials-title" }, "Trials"),
      el("form", { class: "row", "aria-label": "Filter trials" },
        input("filter-from", "From", from), input("filter-to", "To", to), input("filter-kind", "Cell", kind),
        input("filter-recipe", "Recipe", recipe),
        input("filter-strategy", "Strategy", strategy), input("filter-outcome", "Outcome", outcome), csv),
      el("table", { "aria-label": "Trials" },
        el("thead", {}, el("tr", {}, ["Trial", "Started (UTC)", "Cell", "Recipe", "Strategy", "Outcome", "Attempts", "Reason", "Cycle time (s)"].map((h) => el("th", {}, h)))),
        body),
      el("div", { class: "row" }, previous, next, where)),
    el("section", { class: "card", "aria-labelledby": "trial-title" }, detail));

  const load = async () => {
    const query = new URLSearchParams({ limit: kPage });
    for (const [k, v] of Object.entries(filter)) if (v) query.set(k, v);
    if (pageStarts[page]) query.set("before", pageStarts[page]);
    const result = await api("GET", `/trials?${query}`);
    body.replaceChildren(...result.trials.map((t) => {
      const row = el("tr", { class: "selectable", tabindex: 0, "data-id": t.id, "aria-selected": String(String(t.id) === selectedId) },
        el("td", { class: "num" }, el("a", { href: `#/trials/${t.id}` }, t.id)), el("td", {}, t.started_utc), el("td", {}, t.kind ?? "meat"), el("td", {}, t.recipe),
        el("td", {}, t.strategy), el("td", {}, t.outcome ? outcomeChip(t.outcome) : t.state),
        el("td", { class: "num" }, t.kind === "pcb" && t.jumps !== undefined ? t.jumps + 1 : t.attempts ?? 1), el("td", {}, t.reason),
        el("td", { class: "num" }, fmt(t.duration_s, 2)));
      row.addEventListener("click", () => (location.hash = `#/trials/${t.id}`));
      row.addEventListener("keydown", (e) => e.key === "Enter" && (location.hash = `#/trials/${t.id}`));
      return row;
    }));
    if (!result.trials.length) body.append(el("tr", {}, el("td", { colspan: 9 }, "No trials match.")));
    const nextBefore = result.next ? new URL(result.next, location.origin).searchParams.get("before") : null;
    pageStarts[page + 1] = nextBefore;
    previous.disabled = page === 0;
    next.disabled = !nextBefore;
    where.textContent = `Page ${page + 1}`;
  };
  const refilter = () => {
    filter.from = from.value;
    // The day picked is inclusive: trials before the next day.
    filter.to = to.value ? new Date(Date.parse(to.value) + 86400000).toISOString().slice(0, 10) : "";
    filter.kind = kind.value;
    filter.recipe = recipe.value;
    filter.strategy = strategy.value;
    filter.outcome = outcome.value;
    pageStarts.length = 1;
    page = 0;
    load();
  };
  for (const control of [from, to, kind, recipe, strategy, outcome]) control.addEventListener("change", refilter);
  previous.addEventListener("click", () => { page = Math.max(0, page - 1); load(); });
  next.addEventListener("click", () => { page += 1; load(); });
  await load();

  if (!selectedId) {
    detail.append(el("h2", { id: "trial-title" }, "Trial"), el("p", { class: "hint" }, "Pick a trial in the table."));
    return () => {};
  }
  const t = await api("GET", `/trials/${selectedId}`);
  if (t.food) {
    detail.append(el("h2", { id: "trial-title" }, `Trial ${t.id} `, t.outcome ? outcomeChip(t.outcome) : t.state),
      el("p", {}, el("strong", {}, "Classification: "), t.reason || "–"), foodTrialDetail(t.food));
    return () => {};
  }
  if (t.smart_cup) {
    const { node, chart } = smartCupDetail(t);
    detail.append(el("h2", { id: "trial-title" }, `Trial ${t.id} `, t.outcome ? outcomeChip(t.outcome) : t.state),
      el("p", {}, el("strong", {}, "Classification: "), t.reason || "–"), node);
    return () => chart.destroy();
  }
  const traceBox = el("div", { id: "trial-trace" });
  const cups = t.analytics?.cups || [];
  detail.append(
    el("h2", { id: "trial-title" }, `Trial ${t.id} `, t.outcome ? outcomeChip(t.outcome) : t.state),
    el("p", {}, el("strong", {}, "Classification: "), t.reason || "–"),
    attemptsList(t),
    el("div", { class: "grid" },
      el("div", {}, el("h2", {}, "Recorded vacuum trace"), traceBox),
      el("div", {}, el("h2", {}, "Plan, top view"),
        el("div", { class: "plan", id: "trial-plan" }, t.plan ? planTopView(t.plan, t.cloud_preview_m) : el("p", {}, "No plan (the capture or the planner failed).")))),
    el("h2", {}, "Analytics"),
    el("table", { "aria-label": "Analytics" },
      el("thead", {}, el("tr", {}, ["Cup", "t0 (s)", "t1 (s)", "Equilibrium (kPa)", "Leak (mbar/s)", "Leakage class", "Min in move (kPa)"].map((h) => el("th", {}, h)))),
      el("tbody", {}, cups.map((c, i) => el("tr", {}, el("td", {}, i + 1), el("td", { class: "num" }, fmt(c.t0_s, 3)),
        el("td", { class: "num" }, fmt(c.t1_s, 3)), el("td", { class: "num" }, fmt(c.equilibrium_pa / 1000)),
        el("td", { class: "num" }, fmt(c.leak_mbar_per_s)), el("td", {}, c.leakage_class),
        el("td", { class: "num" }, fmt(c.min_during_move_pa / 1000)))))));
  const chart = new TraceChart(traceBox, { label: "Recorded vacuum trace", height: 260 });
  if (t.traces.length) {
    const first = t.traces[0];
    const x = first.vacuum_kpa.map((_, i) => first.start_s + i / first.sample_rate_hz);
    chart.setTraces(x, [0, 1, 2].map((c) => t.traces.find((tr) => tr.cup === c)?.vacuum_kpa || []));
    traceBox.dataset.samples = String(x.length);
  }
  chart.setPhases(t.events);
  const recipeRow = recipes.find((r) => r.name === t.recipe);
  if (recipeRow) chart.setThresholds(recipeThresholds(recipeRow.recipe));
  return () => chart.destroy();
}
