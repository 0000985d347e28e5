// What the browser tests and the console benchmark share: a `pickcell serve`
// on a fresh database and an ephemeral port, and Debian's chromium, headless.

import { spawn } from "node:child_process";
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { createRequire } from "node:module";
import { tmpdir } from "node:os";
import { dirname, join } from "node:path";
import { createInterface } from "node:readline";
import { fileURLToPath } from "node:url";

export const root = join(dirname(fileURLToPath(import.meta.url)), "..", "..");
const { chromium } = createRequire(join(root, "web", "package.json"))("playwright-core");

/// Starts the server; resolves to {base, stop()}. `speed` as for --speed;
/// `config`, when given, is written to a file for --config (e.g. the cell).
export async function startServer({ speed = "1", adminPassword, config }) {
  const work = mkdtempSync(join(tmpdir(), "pickcell-browser-"));
  const bin = process.env.PICKCELL_BIN || join(root, "build", "release", "server", "pickcell");
  const args = ["serve", "--port", "0", "--speed", speed, "--db", join(work, "b.db"), "--web", join(root, "web", "public")];
  if (config) {
    writeFileSync(join(work, "config.json"), JSON.stringify(config));
    args.push("--config", join(work, "config.json"));
  }
  const server = spawn(bin, args, {
    env: { ...process.env, PICKCELL_ADMIN_PASSWORD: adminPassword, SPDLOG_LEVEL: "warn" },
    stdio: ["ignore", "pipe", "inherit"],
  });
  const stop = () => {
    server.kill("SIGTERM");
    rmSync(work, { recursive: true, force: true });
  };
  for await (const line of createInterface({ input: server.stdout })) {
    const match = line.match(/serving (http:\/\/\S+)/);
    if (match) return { base: match[1], stop };
  }
  stop();
  throw new Error("the server did not start");
}

/// Debian's chromium with the flags that work on this workplace's machines;
/// playwright gives every launch a fresh, empty user data dir of its own.
export function launchChromium() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
}

/// A page in a fresh context (1280 × 900 unless told) that may reach nothing
/// but the server at `base`, and that collects the console's errors into
/// `errors`, but for those `ignore(text)` says a step provoked on purpose.
export async function consolePage(browser, base, errors, { width = 1280, height = 900, ignore = () => false } = {}) {
  const context = await browser.newContext({ viewport: { width, height } });
  const page = await context.newPage();
  page.on("console", (m) => m.type() === "error" && !ignore(m.text()) && errors.push(`${m.text()} (${page.url()})`));
  page.on("pageerror", (e) => errors.push(`${e.message} (${page.url()})`));
  await page.route("**/*", (route) => (route.request().url().startsWith(base) ? route.continue() : route.abort()));
  return page;
}

/// Logs in as admin from the Run page.
export async function logInAsAdmin(page, base, password) {
  await page.goto(`${base}/#/run`);
  await page.getByLabel("Username").fill("admin");
  await page.getByLabel("Password").fill(password);
  await page.getByRole("button", { name: "Log in" }).click();
}
