// The console of a food cell (the food paper): a server configured with the
// three-finger gripper over a belt, on the simulated cell, in Debian's chromium.
//
//   node --test tests/browser/food.test.mjs

import assert from "node:assert/strict";
import { join } from "node:path";
import { test } from "node:test";

import { consolePage, logInAsAdmin } from "./harness.mjs";
import { apiSession, password, serveForTests, shots } from "./test_server.mjs";

const errors = [];

const served = serveForTests({ speed: "10", config: { cell: { tool: "three_finger", station: "belt" } } });

test("an operator runs the burger recipe and sees the camera frame, the vectors and the grasp", async (t) => {
  const { base, browser } = served;
  const page = await consolePage(browser, base, errors);

  await t.test("log in and see a food cell with only its recipes", async () => {
    await logInAsAdmin(page, base, password);
    await page.getByRole("heading", { name: "Camera, binary overlay" }).waitFor();
    const options = await page.getByLabel("Recipe").locator("option").allTextContents();
    assert.ok(options.some((o) => o.startsWith("burger-belt-one")), options.join(", "));
    assert.ok(!options.some((o) => o.startsWith("belly") || o.startsWith("pcb-")), "only the food recipes");
    assert.match(await page.locator("section[aria-labelledby=state-title] .facts").textContent(), /food: three_finger over belt/);
  });
  await t.test("run 6 trials: the frame, each product's vectors, the fingers and the counts", async () => {
    await page.getByLabel("Recipe").selectOption({ label: "burger-belt-one (v1)" });
    assert.match(await page.locator("#recipe-params").textContent(), /burger on the belt, one by one, operational level/);
    await page.getByLabel("Trials", { exact: true }).fill("6");
    await page.getByRole("button", { name: "Start" }).click();
    await page.locator("#cell-state", { hasText: "Complete" }).waitFor({ timeout: 120000 });
    // The image has loaded (a PNG the size of the camera's frame) ...
    await page.waitForFunction(() => {
      const img = document.querySelector("#food-frame");
      return img && img.complete && img.naturalWidth > 100 && img.naturalHeight > 100;
    }, null, { timeout: 30000 });
    // ... and over it each product found has its inertia and grasp vectors.
    await page.locator("#food-overlay line.inertia-vector").first().waitFor({ timeout: 30000 });
    const inertia = await page.locator("#food-overlay line.inertia-vector").count();
    assert.ok(inertia >= 1);
    assert.equal(await page.locator("#food-overlay line.grasp-vector").count(), inertia);
    assert.match(await page.locator("#food-picked").textContent(), /^6 \(S \d+, FL \d+\)/);
    assert.match(await page.locator("#food-rejected").textContent(), /^\d+ \(size \d+, infeasible \d+, risk \d+\)/);
    assert.match(await page.locator("#food-missed").textContent(), /^\d+$/);
    assert.ok(Number(await page.locator("#food-per-min").textContent()) > 0);
    await page.screenshot({ path: join(shots, "run-food.png") });
  });
  await t.test("a picked product shows the three fingers on the grasp ring and its imbalance", async () => {
    // The latest product may have been rejected; follow the live view until a picked one is shown.
    const { cookie } = await apiSession(base);
    const live = await (await fetch(`${base}/api/v1/cell/food`, { headers: { Cookie: cookie } })).json();
    if (live.frame.current.grasp) {
      assert.equal(await page.locator("#food-overlay circle.finger").count(), 3);
      assert.equal(await page.locator("#food-overlay g.grasp-ring").count(), 1);
      assert.match(await page.locator("#food-force").textContent(), /\(-?\d+\.\d\d, -?\d+\.\d\d\) N/);
      assert.match(await page.locator("#food-moment").textContent(), /N·mm/);
      assert.equal(await page.getByRole("table", { name: "Fingers of the current grasp" }).locator("tbody tr").count(), 3);
    } else {
      assert.equal(await page.locator("#food-overlay circle.finger").count(), 0);
      assert.equal(await page.locator("#food-force").textContent(), "–");
    }
  });
  await t.test("a stored food trial shows its vectors, imbalance and fingers", async () => {
    const { cookie } = await apiSession(base);
    const list = await (await fetch(`${base}/api/v1/trials?kind=food&limit=10`, { headers: { Cookie: cookie } })).json();
    assert.equal(list.trials.length, 6);
    await page.goto(`${base}/#/trials/${list.trials[0].id}`);
    await page.locator("#trial-food").waitFor();
    assert.match(await page.locator("#trial-food .facts").textContent(), /Inertia vector V_I\(-?\d+\.\d, -?\d+\.\d\) mm at/);
    assert.equal(await page.getByRole("table", { name: "Fingers" }).locator("tbody tr").count(), 3);
  });
  await t.test("the statistics show failure against size deviation", async () => {
    await page.getByRole("link", { name: "Statistics" }).click();
    await page.getByRole("img", { name: "Failure rate against measured size deviation" }).waitFor();
    const trials = await page.locator("#food-deviation-chart g.deviation-bin").evaluateAll(
      (bins) => bins.reduce((n, b) => n + Number(b.dataset.trials), 0));
    assert.equal(trials, 6);
    assert.match(await page.getByRole("table", { name: "Failure rates by cell" }).textContent(), /food/);
    await page.screenshot({ path: join(shots, "statistics-food.png"), fullPage: true });
  });
  await page.context().close();
});

test("no console errors on the food pages", () => {
  assert.deepEqual(errors, []);
});
