// What each browser test file sets up the same way: one `pickcell serve` and
// one chromium for the file (node:test's before/after), the screenshots'
// folder, the admin's password, and an API session for the checks that read
// the REST answers behind a page.

import { mkdirSync } from "node:fs";
import { join } from "node:path";
import { after, before } from "node:test";

import { launchChromium, root, startServer } from "./harness.mjs";

export const shots = process.env.PICKCELL_SCREENSHOTS || join(root, "build", "release", "screenshots");
export const password = "browser-test-pw";

/// Registers the file's before/after. The returned object's `base` and
/// `browser` are set once `before` has run; `config` is the server's
/// --config (e.g. the cell), `speed` its --speed.
export function serveForTests({ speed, config }) {
  const served = { base: null, browser: null };
  let server;
  before(async () => {
    mkdirSync(shots, { recursive: true });
    server = await startServer({ speed, adminPassword: password, config });
    served.base = server.base;
    served.browser = await launchChromium();
  });
  after(async () => {
    await served.browser?.close();
    server?.stop();
  });
  return served;
}

/// Logs in over the API as the console does: the session cookie from the
/// answer's Set-Cookie and the CSRF token from its body.
export async function apiSession(base, username = "admin", pass = password) {
  const login = await fetch(`${base}/api/v1/login`, {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ username, password: pass }),
  });
  const answer = await login.json();
  return { cookie: login.headers.get("set-cookie").split(";")[0], csrf: answer.csrf, answer };
}
