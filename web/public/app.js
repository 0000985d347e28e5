// A minimal page: log in, then show GET /api/v1/cell every second.
// The operator console proper (recipes, cycles, live gauges) replaces it.

const api = "/api/v1";
let csrf = sessionStorage.getItem("pickcell.csrf") || "";

async function call(method, path, body) {
  const headers = { "Accept": "application/json" };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  if (method !== "GET" && csrf) headers["X-CSRF-Token"] = csrf;
  const response = await fetch(api + path, {
    method, headers, credentials: "same-origin",
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const data = response.status === 204 ? null : await response.json();
  if (!response.ok) throw Object.assign(new Error(data.detail || response.statusText), { status: response.status });
  return data;
}

function show(id, visible) { document.getElementById(id).hidden = !visible; }

function render(cell) {
  document.getElementById("state").textContent = cell.state;
  const facts = {
    "Recipe": cell.recipe ? `${cell.recipe.name} v${cell.recipe.version}` : "none selected",
    "Cycle": cell.cycle ? `${cell.cycle.trials_done} / ${cell.cycle.requested_trials} trials` : "none",
    "Last trial": cell.last_trial ? `${cell.last_trial.outcome} (${cell.last_trial.reason || "ok"})` : "none",
    "Alarms": cell.alarms.length ? cell.alarms.map((a) => a.message).join("; ") : "none",
    "Drivers": cell.drivers.map((d) => `${d.device}: ${d.state}`).join(", ") || "not started",
  };
  const list = document.getElementById("cell-facts");
  list.replaceChildren(...Object.entries(facts).flatMap(([k, v]) => {
    const dt = document.createElement("dt"); dt.textContent = k;
    const dd = document.createElement("dd"); dd.textContent = v;
    return [dt, dd];
  }));
}

async function refresh() {
  try {
    render(await call("GET", "/cell"));
    show("login", false); show("cell", true);
  } catch (error) {
    if (error.status === 401) { show("cell", false); show("login", true); }
  }
}

document.getElementById("login").addEventListener("submit", async (event) => {
  event.preventDefault();
  const form = new FormData(event.target);
  try {
    const session = await call("POST", "/login", { username: form.get("username"), password: form.get("password") });
    csrf = session.csrf;
    sessionStorage.setItem("pickcell.csrf", csrf);
    document.getElementById("who").textContent = `${session.user} (${session.role})`;
    document.getElementById("login-error").textContent = "";
    refresh();
  } catch (error) {
    document.getElementById("login-error").textContent = error.message;
  }
});

document.getElementById("logout").addEventListener("click", async () => {
  await call("POST", "/logout").catch(() => {});
  csrf = "";
  sessionStorage.removeItem("pickcell.csrf");
  refresh();
});

refresh();
setInterval(refresh, 1000);
