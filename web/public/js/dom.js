// Small DOM helpers: elements from tags and attributes, text always as text.

export function el(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (value === undefined || value === null || value === false) continue;
    if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
    else if (key === "class") node.className = value;
    else node.setAttribute(key, value === true ? "" : value);
  }
  for (const child of children.flat(Infinity)) {
    if (child === null || child === undefined || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

export function svg(tag, attributes = {}, ...children) {
  const node = document.createElementNS("http://www.w3.org/2000/svg", tag);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, value);
  for (const child of children.flat(Infinity)) {
    if (child === null || child === undefined) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

const outcomeText = { S: "Success", FL: "Lost in lift", FM: "Lost in move", FML: "Multiple lifted", aborted: "Aborted" };

/// An outcome chip: colour, symbol and text, never colour alone.
export function outcomeChip(outcome, title) {
  const key = outcome || "aborted";
  return el("span", { class: `chip ${key}`, title: title || outcomeText[key] || key }, `${key} ${outcomeText[key] || ""}`.trim());
}

/// Disables a control the user may not use, with the reason as a hint.
export function allow(control, allowed, reason) {
  control.disabled = !allowed;
  if (!allowed && reason) control.title = reason;
  else control.removeAttribute("title");
  return control;
}

export const kpa = (pa) => pa / 1000;
export const mm = (m) => m * 1000;
export function fmt(value, digits = 1) {
  return value === null || value === undefined || Number.isNaN(value) ? "–" : Number(value).toFixed(digits);
}
