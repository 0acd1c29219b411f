/** fetch with the session cookie, the CSRF header on unsafe methods, and the API's JSON errors
 * turned into an {@link ApiError}. */

export const API = "/api/v1";
const CSRF_COOKIE = "vizmo_csrf";
const SAFE = new Set(["GET", "HEAD", "OPTIONS"]);

/** The API's error body `{error, message, file, line, detail}` with the HTTP status. */
export class ApiError extends Error {
  constructor(
    readonly status: number,
    readonly code: string,
    message: string,
    readonly file: string | null = null,
    readonly line: number | null = null,
  ) {
    super(message);
  }

  /** "file:line: message" when the error names a place, as the CLI prints it. */
  get where(): string {
    if (this.file === null) return this.message;
    return this.line === null
      ? `${this.file}: ${this.message}`
      : `${this.file}:${this.line}: ${this.message}`;
  }
}

export function cookie(name: string, cookies: string): string | null {
  for (const part of cookies.split(";")) {
    const [key, ...rest] = part.trim().split("=");
    if (key === name) return decodeURIComponent(rest.join("="));
  }
  return null;
}

export function csrfHeaders(method: string): Record<string, string> {
  if (SAFE.has(method.toUpperCase())) return {};
  const token = cookie(CSRF_COOKIE, document.cookie);
  return token === null ? {} : { "X-CSRF-Token": token };
}

export async function errorOf(response: Response): Promise<ApiError> {
  let body: unknown = null;
  try {
    body = await response.json();
  } catch {
    // not JSON: fall through to the status text
  }
  if (body !== null && typeof body === "object" && "message" in body) {
    const e = body as {
      error?: string;
      message: string;
      file?: string | null;
      line?: number | null;
    };
    return new ApiError(
      response.status,
      e.error ?? "error",
      e.message,
      e.file ?? null,
      e.line ?? null,
    );
  }
  return new ApiError(response.status, "http", `${response.status} ${response.statusText}`);
}

export interface RequestOptions {
  json?: unknown;
  body?: BodyInit;
  headers?: Record<string, string>;
  signal?: AbortSignal;
}

export async function send(
  method: string,
  url: string,
  options: RequestOptions = {},
): Promise<Response> {
  const headers: Record<string, string> = { ...csrfHeaders(method), ...options.headers };
  let body = options.body;
  if (options.json !== undefined) {
    headers["Content-Type"] = "application/json";
    body = JSON.stringify(options.json);
  }
  const init: RequestInit = { method, headers, credentials: "same-origin" };
  if (body !== undefined) init.body = body;
  if (options.signal !== undefined) init.signal = options.signal;
  const response = await fetch(url, init);
  if (!response.ok) throw await errorOf(response);
  return response;
}

export async function getJson<T>(url: string, signal?: AbortSignal): Promise<T> {
  const options: RequestOptions = signal === undefined ? {} : { signal };
  return (await send("GET", url, options)).json() as Promise<T>;
}

export async function sendJson<T>(method: string, url: string, json: unknown): Promise<T> {
  return (await send(method, url, { json })).json() as Promise<T>;
}

export async function getBuffer(url: string, signal?: AbortSignal): Promise<ArrayBuffer> {
  const options: RequestOptions = signal === undefined ? {} : { signal };
  return (await send("GET", url, options)).arrayBuffer();
}

/** What to tell the user of a failure: an API error with its file and line, else its message. */
export function errorText(error: unknown): string {
  if (error instanceof ApiError) return error.where;
  return error instanceof Error ? error.message : String(error);
}
