// The REST API under /api/v1: the session cookie goes with every call, the
// CSRF token with every change. Errors carry the server's problem document.
// The cookie is HttpOnly and its secret is in no answer: script only ever
// holds the CSRF token, which is worthless without the cookie.

const base = "/api/v1";
let csrf = sessionStorage.getItem("pickcell.csrf") || "";

export class ApiError extends Error {
  constructor(status, problem) {
    super(problem?.detail || `HTTP ${status}`);
    this.status = status;
    this.pointer = problem?.pointer || "";
  }
}

export async function api(method, path, body) {
  const headers = { Accept: "application/json" };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  if (method !== "GET" && csrf) headers["X-CSRF-Token"] = csrf;
  const response = await fetch(base + path, {
    method,
    headers,
    credentials: "same-origin",
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const type = response.headers.get("Content-Type") || "";
  const data = response.status === 204 ? null : type.includes("json") ? await response.json() : await response.text();
  if (!response.ok) throw new ApiError(response.status, typeof data === "object" ? data : null);
  return data;
}

/// The CSRF token of a session found on start (the cookie outlived the tab).
export function useCsrf(token) {
  csrf = token;
  sessionStorage.setItem("pickcell.csrf", csrf);
}

export async function login(username, password) {
  const session = await api("POST", "/login", { username, password });
  csrf = session.csrf;
  sessionStorage.setItem("pickcell.csrf", csrf);
  return session;
}

/// Drops the CSRF token (the session ended on the server, or at logout).
export function forgetSession() {
  csrf = "";
  sessionStorage.removeItem("pickcell.csrf");
}

export async function logout() {
  try {
    await api("POST", "/logout");
  } finally {
    forgetSession();
  }
}
