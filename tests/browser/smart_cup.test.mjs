// The console of a smart-cup cell (PCB paper): a server configured with the
// smart cup over a table, on the simulated cell, in Debian's chromium.
//
//   node --test tests/browser/smart_cup.test.mjs

import assert from "node:assert/strict";
import { join } from "node:path";
import { test } from "node:test";

import { consolePage, logInAsAdmin } from "./harness.mjs";
import { apiSession, password, serveForTests, shots } from "./test_server.mjs";

const errors = [];

const served = serveForTests({ speed: "10", config: { cell: { tool: "smart_cup", station: "table" } } });

test("an operator runs the smart cup on raw boards and follows the jumps", async (t) => {
  const { base, browser } = served;
  const page = await consolePage(browser, base, errors);

  await t.test("log in and see a smart-cup cell with only its recipes", async () => {
    await logInAsAdmin(page, base, password);
    await page.getByRole("img", { name: "Chamber vacuum trace" }).waitFor();
    const options = await page.getByLabel("Recipe").locator("option").allTextContents();
    assert.ok(options.some((o) => o.startsWith("pcb-l2-table-haptic")), options.join(", "));
    assert.ok(!options.some((o) => o.startsWith("belly") || o.includes("-belt-")), "only the table's smart-cup recipes");
    assert.match(await page.locator(".facts").textContent(), /pcb: smart_cup over table/);
  });
  await t.test("pick the haptic raw-board recipe", async () => {
    await page.getByLabel("Recipe").selectOption({ label: "pcb-l2-table-haptic (v1)" });
    assert.match(await page.locator("#recipe-params").textContent(), /ΔL 5\.0 mm, ΔH 15 mm, hold 2000 Pa, noise 10 Pa/);
  });
  await t.test("run 4 trials: chamber samples, attempts on the board and the jump count arrive", async () => {
    await page.getByLabel("Trials", { exact: true }).fill("4");
    await page.getByRole("button", { name: "Start" }).click();
    await page.waitForFunction(() => Number(document.querySelector("#chamber-trace")?.dataset.samples || 0) > 20);
    await page.locator("#board-view g.attempt").first().waitFor({ timeout: 30000 });
    assert.ok((await page.locator("#board-view polygon").count()) === 1, "the board's outline is drawn");
    await page.locator("#cell-state", { hasText: "Complete" }).waitFor({ timeout: 120000 });
    assert.equal(await page.locator("ul[aria-label='Last trials'] li").count(), 4);
    const attempts = await page.locator("#board-view g.attempt").count();
    const jumps = Number(await page.locator("#jump-count").textContent());
    assert.equal(attempts, jumps + 1, "the last trial's attempts are its jumps plus one");
    await page.screenshot({ path: join(shots, "run-smart-cup.png") });
  });
  await t.test("a trial with jumps shows its attempts, arrows and chamber trace", async () => {
    const { cookie } = await apiSession(base);
    const list = await (await fetch(`${base}/api/v1/trials?kind=pcb&limit=10`, { headers: { Cookie: cookie } })).json();
    assert.equal(list.trials.length, 4);
    const jumped = list.trials.find((t) => t.jumps > 0) || list.trials[0];
    await page.goto(`${base}/#/trials/${jumped.id}`);
    await page.getByRole("img", { name: "Recorded chamber vacuum trace" }).waitFor();
    assert.ok(Number(await page.locator("#trial-trace").getAttribute("data-samples")) > 10);
    assert.equal(await page.getByRole("table", { name: "Attempts", exact: true }).locator("tbody tr").count(), jumped.jumps + 1);
    assert.equal(await page.locator("#trial-board g.attempt").count(), jumped.jumps + 1);
    assert.match(await page.locator("#trial-jumps").textContent(), new RegExp(`Jumps: ${jumped.jumps}`));
    await page.screenshot({ path: join(shots, "trial-smart-cup.png"), fullPage: true });
  });
  await t.test("the recipe editor shows the smart cup's fields and refuses a bad step", async () => {
    await page.getByRole("link", { name: "Recipes" }).click();
    await page.getByRole("link", { name: "pcb-l2-table-haptic", exact: true }).click();
    await page.getByRole("img", { name: /Smart cup: four chambers/ }).waitFor();
    assert.equal(await page.getByLabel("hold vacuum (Pa)", { exact: true }).inputValue(), "2000");
    assert.equal(await page.getByLabel("adaptive step", { exact: true }).isChecked(), false);
    await page.getByLabel("step (mm)", { exact: true }).fill("500");
    await page.getByRole("button", { name: "Save as a new version" }).click();
    await page.locator("#f-smart_cup-step_m-error").filter({ hasText: /out of range/ }).waitFor();
    errors.splice(0); // the refused save logged its 400, on purpose
  });
  await t.test("the statistics group by cell", async () => {
    await page.getByRole("link", { name: "Statistics" }).click();
    const table = page.getByRole("table", { name: "Failure rates by cell" });
    await table.waitFor();
    assert.match(await table.textContent(), /pcb/);
    await page.screenshot({ path: join(shots, "statistics-smart-cup.png"), fullPage: true });
  });
  await page.context().close();
});

test("no console errors on the smart-cup pages", () => {
  assert.deepEqual(errors, []);
});
