// The Run page: pick a recipe, start and command cycles, and watch the cell
// live: the phase, progress and outcomes, and what the cell's kind measures
// (the piston cups' vacuum traces and gauges, the smart cup's chambers and
// its attempts on the board, or the food cell's camera frame and grasp).

import { api } from "./api.js";
import { allow, el, outcomeChip } from "./dom.js";
import { banner } from "./main.js";
import { FoodLive } from "./food_live.js";
import { MeatLive } from "./meat_live.js";
import { SmartCupLive } from "./smart_cup_live.js";
import { Stream } from "./stream.js";

/// Whether a recipe is for this cell's tool and station (recipes without
/// them are the piston cups' over a meat box).
const forCell = (cell, row) => (row.recipe.tool ?? "piston_cups") === (cell.tool ?? "piston_cups") &&
  (row.recipe.station ?? "meat_box") === (cell.station ?? "meat_box");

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
  let cell = cellInitial;
  const Live = cell.kind === "pcb" ? SmartCupLive : cell.kind === "food" ? FoodLive : MeatLive;
  const recipes = recipeList.recipes.filter((r) => forCell(cell, r));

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
    if (!r) return (params.textContent = `No recipe for this cell (${cell.tool ?? "piston_cups"} over ${cell.station ?? "meat_box"})`);
    params.textContent = Live.describe(r);
    live.setRecipe(r.recipe);
  };

  // Live displays.
  const live = new Live();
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
        live.main),
      el("div", {},
        live.side,
        el("section", { class: "card", "aria-labelledby": "state-title" },
          el("h2", { id: "state-title" }, "Cell ", state), facts,
          el("h2", {}, "Last trials"), chips),
        el("section", { class: "card", "aria-labelledby": "alarms-title" },
          el("h2", { id: "alarms-title" }, "Alarms and drivers"), alarms, drivers))));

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
      Cell: `${cell.kind ?? "meat"}: ${cell.tool ?? "piston_cups"} over ${cell.station ?? "meat_box"}`,
      Mode: `${cell.mode}${cell.simulated ? `, simulated ×${cell.speed}` : ""}`,
    };
    facts.replaceChildren(...Object.entries(rows).flatMap(([k, v]) => [el("dt", {}, k), el("dd", {}, v)]));
    alarms.replaceChildren(...(cell.alarms.length ? cell.alarms.map((a) => el("li", { class: "alarm" }, `${a.severity}: ${a.message}`))
      : [el("li", {}, "No alarms")]));
    // Each device's driver and lifecycle state; a safety stop and an Error's reason in plain words.
    drivers.replaceChildren(...cell.drivers.map((d) => el("li", { class: d.state === "error" || d.safety_stop ? "alarm" : "" },
      `${d.device} (${d.driver}): ${d.state}${d.robot_state ? `, ${d.robot_state}` : ""}`
      + `${d.safety_stop ? ` (${d.safety_stop})` : ""}${d.message ? ` — ${d.message}` : ""}`)));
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

  const stream = new Stream([...Live.topics, "trial", "state", "alarm"], {
    ...live.handlers(),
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
    live.destroy();
  };
}
