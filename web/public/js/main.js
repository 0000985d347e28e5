// The console's shell: login, navigation between the four pages, the banner.

import { api, forgetSession, login, logout, useCsrf } from "./api.js";
import { renderRun } from "./run_page.js";
import { renderRecipes } from "./recipes_page.js";
import { renderTrials } from "./trials_page.js";
import { renderStats } from "./stats_page.js";

const pages = { run: renderRun, recipes: renderRecipes, trials: renderTrials, stats: renderStats };
let session = null;
let leave = null; // the current page's clean-up (stream, timers)

const $ = (id) => document.getElementById(id);

export function banner(text, bad = false) {
  const node = $("banner");
  node.hidden = !text;
  node.textContent = text || "";
  node.classList.toggle("bad", bad);
}

function showLogin() {
  session = null;
  $("nav").hidden = true;
  $("logout").hidden = true;
  $("who").textContent = "";
  $("view").replaceChildren();
  $("login").hidden = false;
  $("login-username").focus();
}

async function route() {
  if (!session) return;
  const name = (location.hash.replace(/^#\//, "").split("/")[0] || "run");
  const page = pages[name] ? name : "run";
  for (const link of document.querySelectorAll("#nav a")) {
    if (link.getAttribute("href") === `#/${page}`) link.setAttribute("aria-current", "page");
    else link.removeAttribute("aria-current");
  }
  if (leave) leave();
  leave = null;
  banner("");
  const view = $("view");
  view.replaceChildren();
  try {
    leave = await pages[page](view, session, location.hash.split("/").slice(2));
  } catch (error) {
    if (error.status === 401) return showLogin();
    banner(`Could not load the page: ${error.message}`, true);
  }
}

async function start() {
  try {
    session = await api("GET", "/session");
  } catch {
    session = null;
  }
  if (!session?.authenticated) return showLogin();
  if (session.csrf) useCsrf(session.csrf);
  $("login").hidden = true;
  $("nav").hidden = false;
  $("logout").hidden = false;
  $("who").textContent = `${session.user} (${session.role})`;
  await route();
}

$("login").addEventListener("submit", async (event) => {
  event.preventDefault();
  $("login-error").textContent = "";
  try {
    await login($("login-username").value, $("login-password").value);
    $("login-password").value = "";
    await start();
  } catch (error) {
    $("login-error").textContent = error.message;
  }
});

$("logout").addEventListener("click", async () => {
  if (leave) leave();
  leave = null;
  await logout().catch(() => {});
  showLogin();
});

// A stream closed by the server because the login no longer holds.
window.addEventListener("pickcell:session-ended", (event) => {
  if (!session) return;
  if (leave) leave();
  leave = null;
  forgetSession();
  showLogin();
  $("login-error").textContent = `You were logged out: ${event.detail || "the session ended"}.`;
});

window.addEventListener("hashchange", route);
start();
