// The operator console in a real browser: Debian's chromium, headless, driven
// by playwright-core, against `pickcell serve` on the simulated cell.
//
//   node --test tests/browser/        (PICKCELL_BIN, PICKCELL_SCREENSHOTS optional)

import assert from "node:assert/strict";
import { join } from "node:path";
import { test } from "node:test";

import { consolePage } from "./harness.mjs";
import { apiSession, password, serveForTests, shots } from "./test_server.mjs";

const served = serveForTests({ speed: "20" });
const consoleErrors = [];
let expectedStatus = 0; // a status the step provokes on purpose, not an error of the page

function newPage(width = 1280, height = 800) {
  return consolePage(served.browser, served.base, consoleErrors, {
    width, height, ignore: (text) => expectedStatus && text.includes(`status of ${expectedStatus}`),
  });
}

async function logIn(page, user, pass) {
  await page.goto(`${served.base}/#/run`);
  await page.getByLabel("Username").fill(user);
  await page.getByLabel("Password").fill(pass);
  await page.getByRole("button", { name: "Log in" }).click();
  await page.getByRole("link", { name: "Run" }).waitFor();
}

// The admin's own session, as a browser holds one: the cookie from the login
// answer's Set-Cookie and the CSRF token from its body (which has no secret).
let adminSession = null;

async function adminApi(method, path, body) {
  if (!adminSession) {
    adminSession = await apiSession(served.base);
    assert.equal(adminSession.answer.token, undefined);
  }
  const response = await fetch(`${served.base}/api/v1${path}`, {
    method,
    headers: { "Content-Type": "application/json", Cookie: adminSession.cookie, "X-CSRF-Token": adminSession.csrf },
    body: body && JSON.stringify(body),
  });
  return response.status === 204 ? null : response.json();
}

test("an operator runs three trials and follows them to the trial record", async (t) => {
  const page = await newPage();
  await t.test("log in", async () => {
    await logIn(page, "admin", password);
    assert.match(await page.locator("#who").textContent(), /admin/);
  });
  await t.test("pick a recipe", async () => {
    await page.getByLabel("Recipe").selectOption({ label: "belly-rolling (v1)" });
    assert.match(await page.locator("#recipe-params").textContent(), /rolling; piston spacing 150 mm/);
  });
  await t.test("start 3 trials and see samples arrive in the vacuum trace", async () => {
    await page.getByLabel("Trials", { exact: true }).fill("3");
    await page.getByRole("button", { name: "Start" }).click();
    const trace = page.getByRole("img", { name: "Vacuum trace" });
    await page.waitForFunction(() => Number(document.querySelector("#vacuum-trace")?.dataset.samples || 0) > 500);
    assert.ok(Number(await trace.getAttribute("data-samples")) > 500);
    await page.locator("#cell-state", { hasText: "Complete" }).waitFor({ timeout: 30000 });
    assert.equal(await page.locator("ul[aria-label='Last trials'] li").count(), 3);
    await page.screenshot({ path: join(shots, "run.png") });
  });
  await t.test("see 3 new rows in the trials table", async () => {
    await page.getByRole("link", { name: "Trials" }).click();
    const rows = page.getByRole("table", { name: "Trials" }).locator("tbody tr");
    await rows.first().waitFor();
    assert.equal(await rows.count(), 3);
    await page.screenshot({ path: join(shots, "trials.png") });
  });
  await t.test("open one trial and see its plan and trace", async () => {
    await page.getByRole("table", { name: "Trials" }).locator("tbody tr").first().click();
    await page.getByRole("img", { name: /Plan top view/ }).waitFor();
    assert.ok((await page.locator("#trial-plan circle").count()) > 100, "the plan shows the captured points");
    assert.ok(Number(await page.locator("#trial-trace").getAttribute("data-samples")) > 500);
    await page.getByRole("img", { name: "Recorded vacuum trace" }).waitFor();
    await page.screenshot({ path: join(shots, "trial.png"), fullPage: true });
  });
  await t.test("an out-of-range recipe value is refused next to the field", async () => {
    await page.getByRole("link", { name: "Recipes" }).click();
    await page.getByRole("link", { name: "belly-flat", exact: true }).click();
    await page.getByRole("heading", { name: /belly-flat, version 1/ }).waitFor();
    const spacing = page.getByLabel("spacing (mm)");
    await spacing.fill("5000");
    expectedStatus = 400;
    await page.getByRole("button", { name: "Save as a new version" }).click();
    const error = page.locator("#f-gripper-spacing_m-error");
    await error.filter({ hasText: /spacing_m/ }).waitFor();
    assert.equal(await spacing.getAttribute("aria-invalid"), "true");
    assert.match(await error.textContent(), /out of range/);
    expectedStatus = 0;
  });
  await t.test("a new recipe starts from the one shown", async () => {
    await page.getByLabel("spacing (mm)").fill("160");
    await page.getByLabel("New recipe name").fill("belly-flat-wide");
    await page.getByRole("button", { name: "Create recipe" }).click();
    await page.getByRole("heading", { name: /belly-flat-wide, version 1/ }).waitFor();
    assert.equal(await page.getByLabel("spacing (mm)").inputValue(), "160");
    await page.screenshot({ path: join(shots, "recipes.png"), fullPage: true });
  });
  await t.test("a recipe is deleted after a second confirmation", async () => {
    await page.getByRole("button", { name: "Delete recipe" }).click();
    await page.getByRole("button", { name: "Keep it" }).click();  // nothing happens
    assert.equal(await page.getByRole("table", { name: "Recipes" }).getByText("belly-flat-wide").count(), 1);
    await page.getByRole("button", { name: "Delete recipe" }).click();
    await page.getByRole("button", { name: "Yes, delete belly-flat-wide" }).click();
    await page.getByRole("table", { name: "Recipes" }).getByText("belly-flat-wide").waitFor({ state: "detached" });
    assert.equal((await adminApi("GET", "/recipes/belly-flat-wide")).status, 404);  // a problem document
  });
  await t.test("the statistics page shows Table I", async () => {
    // A second strategy in the record, for the table and the chart.
    await adminApi("POST", "/cycles", { recipe: "belly-flat", trials: 12 });
    for (let i = 0; i < 600; i++) {
      const cell = await adminApi("GET", "/cell");
      if (cell.state === "Complete") break;
      await new Promise((r) => setTimeout(r, 50));
    }
    await page.getByRole("link", { name: "Statistics" }).click();
    const table = page.getByRole("table", { name: "Failure rates by strategy" });
    await table.waitFor();
    assert.match(await table.textContent(), /rolling/);
    assert.match(await table.textContent(), /flat/);
    await page.getByRole("img", { name: "Failure rates by class, stacked" }).first().waitFor();
    // OEE by day (no shifts configured): today's row, with its trials and a percentage.
    const oee = page.getByRole("table", { name: "OEE by day" });
    await oee.waitFor();
    const today = new Date().toISOString().slice(0, 10);
    const row = oee.getByRole("row").filter({ hasText: today });
    assert.equal(await row.count(), 1);
    assert.match(await row.textContent(), /\d+\.\d %/);
    const cells = await row.getByRole("cell").allTextContents();
    assert.ok(Number(cells[3]) >= 12, `trials today: ${cells[3]}`);
    await page.screenshot({ path: join(shots, "statistics.png"), fullPage: true });
  });
  await t.test("a regrasped trial lists its released attempts, and the statistics count attempts", async () => {
    await adminApi("POST", "/cycles", { recipe: "belly-flat-regrasp", trials: 12 });
    for (let i = 0; i < 1200; i++) {
      const cell = await adminApi("GET", "/cell");
      if (cell.state === "Complete") break;
      await new Promise((r) => setTimeout(r, 50));
    }
    const { trials } = await adminApi("GET", "/trials?recipe=belly-flat-regrasp&limit=50");
    assert.equal(trials.length, 12);
    const regrasped = trials.find((t) => t.attempts > 1);
    assert.ok(regrasped, "no trial of 12 needed a second attempt");
    await page.goto(`${served.base}/#/trials/${regrasped.id}`);
    const attempts = page.locator("#trial-attempts");
    await attempts.waitFor();
    assert.match(await attempts.textContent(), new RegExp(`Attempts: ${regrasped.attempts}`));
    assert.equal(await attempts.locator("tbody tr").count(), regrasped.attempts - 1);
    await page.getByRole("img", { name: "Recorded vacuum trace" }).waitFor();
    await page.screenshot({ path: join(shots, "trial-regrasp.png"), fullPage: true });
    await page.getByRole("link", { name: "Statistics" }).click();
    const table = page.getByRole("table", { name: "Attempts by recipe" });
    await table.waitFor();
    assert.match(await table.textContent(), /belly-flat-regrasp/);
  });
  await page.context().close();
});

test("a viewer sees the commands disabled", async () => {
  await adminApi("POST", "/users", { username: "vera", password: "viewer-pw-1", role: "viewer" });
  const page = await newPage(768, 1024);
  await logIn(page, "vera", "viewer-pw-1");
  const start = page.getByRole("button", { name: "Start" });
  await start.waitFor();
  assert.equal(await start.isDisabled(), true);
  assert.match(await start.getAttribute("title"), /right/);
  assert.equal(await page.getByRole("button", { name: "Reset" }).isDisabled(), true);
  await page.screenshot({ path: join(shots, "run-viewer-768.png"), fullPage: true });
  await page.context().close();
});

test("a user locked while watching the Run page is sent back to the login, told why", async () => {
  await adminApi("POST", "/users", { username: "lena", password: "operator-pw-1", role: "operator" });
  const page = await newPage();
  await logIn(page, "lena", "operator-pw-1");
  await page.getByRole("button", { name: "Start" }).waitFor();
  expectedStatus = 401; // the page's polling may hear of it first
  await adminApi("PUT", "/users/lena", { locked: true });
  // The server closes her stream (1008) within a second; the console stops reconnecting.
  await page.getByLabel("Username").waitFor({ timeout: 5000 });
  assert.match(await page.locator("#login-error").textContent(), /locked/);
  expectedStatus = 0;
  await page.context().close();
});

test("no console errors on any page", () => {
  assert.deepEqual(consoleErrors, []);
});
