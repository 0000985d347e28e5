// The Recipes page: the catalogue, one recipe's detail and versions, editing
// with the server's validation shown next to the field, and a gripper diagram
// to scale.

import { api } from "./api.js";
import { allow, el, fmt, svg } from "./dom.js";

/// How a JSON key is shown: SI inside, mm and kPa where people read them.
function unitOf(key) {
  if (key.endsWith("_pa")) return { label: "kPa", scale: 1e-3 };
  if (key.endsWith("_m")) return { label: "mm", scale: 1e3 };
  if (key.endsWith("_deg")) return { label: "°", scale: 1 };
  if (key.endsWith("_s")) return { label: "s", scale: 1 };
  return { label: "", scale: 1 };
}
const pretty = (key) => key.replace(/_(pa|m|deg|s)$/, "").replaceAll("_", " ");
const choices = { product: ["belly_skin", "belly", "loin", "back", "other"], strategy: ["flat", "rolling"],
  retry_strategy: ["same", "flat", "rolling"] };

function gripperDiagram(gripper) {
  // Top view, to scale: 1 SVG unit = 1 mm.
  const major = gripper.cup_major_axis_m * 1000;
  const minor = gripper.cup_minor_axis_m * 1000;
  const spacing = gripper.spacing_m * 1000;
  const width = 2 * spacing + minor + 60;
  const height = major + 70;
  const cx = width / 2;
  const cy = major / 2 + 20;
  const cups = [-1, 0, 1].map((k) =>
    svg("ellipse", { cx: cx + k * spacing, cy, rx: minor / 2, ry: major / 2, fill: "rgba(47,111,214,0.15)", stroke: "#2f6fd6", "stroke-width": 3 }));
  return svg("svg", { viewBox: `0 0 ${width} ${height}`, role: "img",
    "aria-label": `Gripper to scale: cups ${fmt(major, 0)} by ${fmt(minor, 0)} mm, ${fmt(spacing, 0)} mm apart` },
    svg("line", { x1: cx - spacing, y1: cy, x2: cx + spacing, y2: cy, stroke: "#555", "stroke-width": 8 }),
    cups,
    svg("line", { x1: cx - spacing, y1: height - 25, x2: cx, y2: height - 25, stroke: "#000", "stroke-width": 2 }),
    svg("text", { x: cx - spacing / 2, y: height - 8, "text-anchor": "middle", "font-size": 16 }, `${fmt(spacing, 0)} mm`),
    svg("text", { x: cx + spacing + minor / 2 + 6, y: cy, "font-size": 16 }, `${fmt(major, 0)} × ${fmt(minor, 0)}`));
}

/// Inputs for every field of the recipe JSON, each knowing its JSON pointer.
function recipeForm(recipe, editable) {
  const inputs = [];
  const field = (pointer, key, value, suffix = "") => {
    const id = `f${pointer.replaceAll("/", "-")}`;
    const unit = unitOf(key);
    let input;
    if (choices[key]) {
      input = el("select", { id }, choices[key].map((c) => el("option", { value: c, selected: c === value }, c)));
    } else if (typeof value === "string") {
      input = el("input", { id, value, readonly: key === "name" });
    } else {
      input = el("input", { id, type: "number", step: "any", value: +(value * unit.scale).toPrecision(10) });
    }
    input.dataset.pointer = pointer;
    input.dataset.scale = unit.scale;
    input.dataset.kind = typeof value;
    allow(input, editable, "Editing recipes needs the engineer role");
    const error = el("span", { class: "field-error", id: `${id}-error`, role: "alert" });
    input.setAttribute("aria-describedby", error.id);
    inputs.push(input);
    return el("div", {}, el("label", { for: id }, `${pretty(key)}${suffix}${unit.label ? ` (${unit.label})` : ""}`), input, error);
  };
  const top = [];
  const groups = [];
  for (const [key, value] of Object.entries(recipe)) {
    if (value && typeof value === "object" && !Array.isArray(value)) {
      const children = [];
      for (const [k, v] of Object.entries(value)) {
        if (Array.isArray(v)) v.forEach((item, i) => children.push(field(`/${key}/${k}/${i}`, k, item, ` ${"xyz"[i] ?? i}`)));
        else children.push(field(`/${key}/${k}`, k, v));
      }
      groups.push(el("fieldset", {}, el("legend", {}, pretty(key)), el("div", { class: "fields" }, children)));
    } else {
      top.push(field(`/${key}`, key, value));
    }
  }
  return { node: el("div", {}, el("div", { class: "fields" }, top), groups), inputs };
}

function readForm(inputs, original) {
  const out = structuredClone(original);
  for (const input of inputs) {
    const path = input.dataset.pointer.split("/").slice(1);
    let target = out;
    for (const part of path.slice(0, -1)) target = target[part];
    const last = path[path.length - 1];
    target[last] = input.dataset.kind === "number" ? Number(input.value) / Number(input.dataset.scale) : input.value;
  }
  return out;
}

export async function renderRecipes(view, session, [selectedId]) {
  const editable = session.rights.includes("edit_recipes");
  const { recipes } = await api("GET", "/recipes");
  const list = el("table", { "aria-label": "Recipes" },
    el("thead", {}, el("tr", {}, ["Name", "Product", "Strategy", "Version"].map((h) => el("th", {}, h)))),
    el("tbody", {}, recipes.map((r) => el("tr", { class: "selectable", "aria-selected": String(String(r.id) === selectedId) },
      el("td", {}, el("a", { href: `#/recipes/${r.id}` }, r.name)), el("td", {}, r.product), el("td", {}, r.strategy),
      el("td", { class: "num" }, r.version)))));
  const detail = el("div");
  view.append(el("div", { class: "grid" },
    el("section", { class: "card", "aria-labelledby": "recipe-detail-title" }, detail),
    el("section", { class: "card", "aria-labelledby": "recipes-title" }, el("h2", { id: "recipes-title" }, "Recipes"), list)));
  const current = recipes.find((r) => String(r.id) === selectedId) || recipes[0];
  if (!current) return detail.append(el("p", {}, "No recipes yet."));

  const { versions } = await api("GET", `/recipes/${current.id}/versions`);
  const form = recipeForm(current.recipe, editable);
  const diagram = el("div", { class: "diagram" }, gripperDiagram(current.recipe.gripper));
  const status = el("p", { role: "status", class: "hint" });
  const save = allow(el("button", { type: "submit", class: "primary" }, "Save as a new version"), editable,
    "Editing recipes needs the engineer role");
  const formNode = el("form", { "aria-label": `Edit ${current.name}` }, form.node, save, status);
  formNode.addEventListener("input", () => {
    try {
      diagram.replaceChildren(gripperDiagram(readForm(form.inputs, current.recipe).gripper));
    } catch {
      // a half-typed value: the diagram waits
    }
  });
  const clearErrors = () => {
    for (const input of [...form.inputs, newName]) {
      input.removeAttribute("aria-invalid");
      document.getElementById(`${input.id}-error`).textContent = "";
    }
    status.textContent = "";
  };
  // The server's message goes next to the field its JSON pointer names.
  const showError = (error, extra = []) => {
    const inputs = [...extra, ...form.inputs];
    const input = inputs.find((i) => i.dataset.pointer === error.pointer) ||
      inputs.find((i) => error.pointer && i.dataset.pointer.startsWith(`${error.pointer}/`));
    if (!input) return (status.textContent = error.message);
    input.setAttribute("aria-invalid", "true");
    document.getElementById(`${input.id}-error`).textContent = error.message;
    input.focus();
  };
  formNode.addEventListener("submit", async (event) => {
    event.preventDefault();
    clearErrors();
    try {
      const saved = await api("PUT", `/recipes/${current.id}`, readForm(form.inputs, current.recipe));
      status.textContent = `Saved as version ${saved.version}.`;
      setTimeout(() => location.reload(), 600);
    } catch (error) {
      showError(error);
    }
  });

  // A new recipe starts as a copy of this one, with the values in the form.
  const newName = el("input", { id: "new-recipe-name", "aria-describedby": "new-recipe-name-error" });
  newName.dataset.pointer = "/name";
  allow(newName, editable, "Creating recipes needs the engineer role");
  const create = allow(el("button", { type: "submit" }, "Create recipe"), editable, "Creating recipes needs the engineer role");
  const createForm = el("form", { class: "row", "aria-label": "New recipe" },
    el("div", {}, el("label", { for: "new-recipe-name" }, "New recipe name"), newName,
      el("span", { class: "field-error", id: "new-recipe-name-error", role: "alert" })), create);
  createForm.addEventListener("submit", async (event) => {
    event.preventDefault();
    clearErrors();
    try {
      const created = await api("POST", "/recipes", { ...readForm(form.inputs, current.recipe), name: newName.value });
      location.hash = `#/recipes/${created.id}`;
    } catch (error) {
      showError(error.pointer === "/name" || !error.pointer ? Object.assign(error, { pointer: "/name" }) : error, [newName]);
    }
  });
  // Deleting asks once more in place; the trials that ran it keep their versions.
  const deleteStatus = el("p", { role: "status", class: "hint" });
  const askDelete = allow(el("button", { type: "button" }, "Delete recipe"), editable,
    "Deleting recipes needs the engineer role");
  const confirmDelete = el("button", { type: "button", class: "danger" }, `Yes, delete ${current.name}`);
  const cancelDelete = el("button", { type: "button" }, "Keep it");
  const confirmRow = el("div", { class: "row", hidden: true },
    el("span", {}, `Delete ${current.name}? New cycles can no longer use it; its trials keep their record.`),
    confirmDelete, cancelDelete);
  askDelete.addEventListener("click", () => {
    confirmRow.hidden = false;
    askDelete.hidden = true;
    cancelDelete.focus();
  });
  cancelDelete.addEventListener("click", () => {
    confirmRow.hidden = true;
    askDelete.hidden = false;
  });
  confirmDelete.addEventListener("click", async () => {
    deleteStatus.textContent = "";
    try {
      await api("DELETE", `/recipes/${current.id}`);
      location.hash = "#/recipes";
    } catch (error) {
      deleteStatus.textContent = error.message;
      cancelDelete.click();
    }
  });

  detail.append(
    el("h2", { id: "recipe-detail-title" }, `${current.name}, version ${current.version}`),
    el("p", { class: "hint" }, editable ? "Every save makes a new version; trials keep the version they ran."
      : "Read only: editing recipes needs the engineer role."),
    diagram, formNode,
    el("h2", {}, "New recipe"), createForm,
    el("h2", {}, "Delete"), askDelete, confirmRow, deleteStatus,
    el("h2", {}, "Versions"),
    el("table", { "aria-label": "Versions" },
      el("thead", {}, el("tr", {}, ["Version", "Saved (UTC)", "Spacing (mm)", "Pressure (kPa)"].map((h) => el("th", {}, h)))),
      el("tbody", {}, versions.map((v) => el("tr", {}, el("td", { class: "num" }, v.version), el("td", {}, v.created_utc),
        el("td", { class: "num" }, fmt(v.recipe.gripper.spacing_m * 1000, 0)),
        el("td", { class: "num" }, fmt(v.recipe.gripper.piston_pressure_pa / 1000, 0)))))));
}
