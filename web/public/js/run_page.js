// The Run page: pick a recipe, start and command cycles, and watch every cup's
// vacuum live (trace and dial gauges), the phase, progress and outcomes.

import { api } from "./api.js";
import { allow, el, fmt, mm, outcomeChip } from "./dom.js";
import { Gauge } from "./gauges.js";
import { banner } from "./main.js";
import { Stream } from "./stream.js";
import { TraceChart, recipeThresholds } from "./trace_chart.js";

const commands = [
  ["Start", "start", "run_cycles"],
  ["Hold", "hold", "run_cycles"],
  ["Resume", "resume", "run_cycles"],
  ["Stop", "stop", "run_cycles"],
  ["Abort", "abort", "recover"],
  ["Reset", "reset", "recover"],
];

export async function renderRun(view, session) {
  const can = (right) => session.rights.includes(right);
  const [cellInitial, recipeList, recent] = await Promise.all([
    api("GET", "/cell"),
    api("GET", "/recipes"),
    api("GET", "/trials?limit=12"),
  ]);
  const recipes = recipeList.recipes;
  let cell = cellInitial;

  // Controls.
  const picker = el("select", { id: "run-recipe" },
    recipes.map((r) => el("option", { value: r.id }, `${r.name} (v${r.version})`)));
  if (cell.recipe) picker.value = cell.recipe.id;
  const params = el("p", { class: "hint", id: "recipe-params" });
  const trials = el("input", { id: "run-trials", type: "number", min: 1, max: 100000, value: 10, inputmode: "numeric" });
  const buttons = Object.fromEntries(commands.map(([text, command]) =>
    [command, el("button", { type: "button", class: command === "start" ? "primary" : "", "data-command": command }, text)]));
  const commandError = el("p", { class: "error", role: "alert" });
  const rightsHint = el("p", { class: "hint" });

  const selected = () => recipes.find((r) => String(r.id) === picker.value);
  const showParams = () => {
    const r = selected();
    if (!r) return (params.textContent = "No recipe");
    const g = r.recipe.gripper;
    params.textContent = `${r.product}, ${r.strategy}; piston spacing ${fmt(mm(g.spacing_m), 0)} mm, ` +
      `piston pressure ${fmt(g.piston_pressure_pa / 1000, 0)} kPa, cups ${fmt(mm(g.cup_major_axis_m), 0)} × ${fmt(mm(g.cup_minor_axis_m), 0)} mm`;
    chart.setThresholds(recipeThresholds(r.recipe));
    for (const gauge of gauges) gauge.setHold(r.recipe.signals.seal_pa / 1000);
  };

  // Live displays.
  const chartBox = el("div", { id: "vacuum-trace" });
  const gaugeBox = el("div", { class: "gauges" });
  const state = el("span", { class: "state", id: "cell-state" });
  const facts = el("dl", { class: "facts" });
  const chips = el("ul", { class: "chips", "aria-label": "Last trials" });
  const alarms = el("ul", { "aria-label": "Alarms" });
  const drivers = el("ul", { "aria-label": "Driver status" });

  view.append(
    el("div", { class: "grid" },
      el("div", {},
        el("section", { class: "card", "aria-labelledby": "controls-title" },
          el("h2", { id: "controls-title" }, "Cycle"),
          el("div", { class: "row" },
            el("div", {}, el("label", { for: "run-recipe" }, "Recipe"), picker),
            el("div", {}, el("label", { for: "run-trials" }, "Trials"), trials),
            el("div", { class: "buttons", role: "group", "aria-label": "Cell commands" }, Object.values(buttons))),
          params, rightsHint, commandError),
        el("section", { class: "card", "aria-labelledby": "trace-title" },
          el("h2", { id: "trace-title" }, "Vacuum trace"), chartBox)),
      el("div", {},
        el("section", { class: "card", "aria-labelledby": "gauges-title" },
          el("h2", { id: "gauges-title" }, "Vacuum gauges"), gaugeBox),
        el("section", { class: "card", "aria-labelledby": "state-title" },
          el("h2", { id: "state-title" }, "Cell ", state), facts,
          el("h2", {}, "Last trials"), chips),
        el("section", { class: "card", "aria-labelledby": "alarms-title" },
          el("h2", { id: "alarms-title" }, "Alarms and drivers"), alarms, drivers))));

  const chart = new TraceChart(chartBox);
  const gauges = [0, 1, 2].map((c) => new Gauge(gaugeBox, `Cup ${c + 1}`));
  showParams();
  picker.addEventListener("change", showParams);

  if (!can("run_cycles")) rightsHint.textContent = `Your role (${session.role}) can watch the cell but not command it.`;
  else if (!can("recover")) rightsHint.textContent = "Abort and reset need the operator role.";

  const render = () => {
    state.textContent = cell.state;
    state.className = `state ${cell.state}`;
    for (const [, command, right] of commands) {
      const allowed = cell.commands.includes(command);
      allow(buttons[command], allowed && can(right),
        !can(right) ? `Needs a role with the right "${right}"` : `Not available while ${cell.state}`);
    }
    allow(picker, can("run_cycles") && cell.commands.includes("start"), "Change the recipe when the cell is not running");
    const c = cell.cycle;
    const rows = {
      Recipe: cell.recipe ? `${cell.recipe.name} v${cell.recipe.version}` : "none selected",
      Progress: c ? `${c.trials_done} / ${c.requested_trials} trials` : "no cycle",
      Phase: c && c.running ? (c.last_phase ? `after ${c.last_phase}` : "starting") : "–",
      Mode: `${cell.mode}${cell.simulated ? `, simulated ×${cell.speed}` : ""}`,
    };
    facts.replaceChildren(...Object.entries(rows).flatMap(([k, v]) => [el("dt", {}, k), el("dd", {}, v)]));
    alarms.replaceChildren(...(cell.alarms.length ? cell.alarms.map((a) => el("li", { class: "alarm" }, `${a.severity}: ${a.message}`))
      : [el("li", {}, "No alarms")]));
    drivers.replaceChildren(...cell.drivers.map((d) => el("li", {}, `${d.device} (${d.driver}): ${d.state}${d.robot_state ? `, ${d.robot_state}` : ""}`)));
  };
  render();

  const addChip = (t) => {
    chips.prepend(el("li", {}, outcomeChip(t.outcome, t.reason)));
    while (chips.children.length > 12) chips.lastChild.remove();
  };
  for (const t of [...recent.trials].reverse()) if (t.outcome) addChip(t);

  const send = async (command) => {
    commandError.textContent = "";
    try {
      if (command === "start") {
        await api("POST", "/cycles", { recipe: Number(picker.value), trials: Number(trials.value) });
        cell = await api("GET", "/cell");
      } else {
        cell = await api("POST", `/cell/${command}`);
      }
      render();
    } catch (error) {
      commandError.textContent = error.message;
    }
  };
  for (const [command, button] of Object.entries(buttons)) button.addEventListener("click", () => send(command));

  let trialShown = null;
  let phases = [];
  const stream = new Stream(["vacuum", "phase", "trial", "state", "alarm"], {
    vacuum: (frame) => {
      if (frame.trial !== trialShown) {
        trialShown = frame.trial;
        phases = [];
        chart.reset();
      }
      chart.append(frame.cups);
      for (const cup of frame.cups) if (cup.kpa.length) gauges[cup.cup]?.set(cup.kpa[cup.kpa.length - 1]);
    },
    phase: (frame) => {
      if (frame.trial !== trialShown) return;
      phases.push(frame);
      chart.setPhases(phases);
    },
    trial: (frame) => addChip(frame),
    state: async () => {
      cell = await api("GET", "/cell");
      render();
    },
    alarm: async () => {
      cell = await api("GET", "/cell");
      render();
    },
  }, ({ connected, lost }) => {
    if (!connected) banner("The live stream is disconnected; reconnecting…", true);
    else if (lost) banner(`The live stream is dropping frames (${lost} lost): this display is behind.`);
    else banner("");
  });
  const poll = setInterval(async () => {
    try {
      cell = await api("GET", "/cell");
      render();
    } catch {
      // the stream's banner tells of a lost connection
    }
  }, 1000);

  return () => {
    clearInterval(poll);
    stream.close();
    chart.destroy();
  };
}
