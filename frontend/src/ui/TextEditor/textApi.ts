/** The file calls of the text editor: download a file's text with its revision, save text
 * on a base revision (or as a new file), and check text with the backend's readers. */
import type { FileRevision, Schema } from "@vizmo/shared-schema";
import { API, send } from "../../api/http";
import type { CheckTextResponse } from "./checks";

export interface FileText {
  text: string;
  revision: number;
}

const fileUrl = (workspace: string, path: string): string =>
  `${API}/workspaces/${encodeURIComponent(workspace)}/files/` +
  path.split("/").map(encodeURIComponent).join("/");

export async function downloadText(workspace: string, path: string): Promise<FileText> {
  const response = await send("GET", fileUrl(workspace, path));
  const revision = Number(response.headers.get("X-Vizmo-Revision"));
  return { text: await response.text(), revision };
}

/** Save `text` at `path` as the revision after `base`, or as a new file with `base` null (a
 * 409 ApiError when someone saved meanwhile, or when the new file exists). */
export async function saveText(
  workspace: string,
  path: string,
  text: string,
  base: number | null,
): Promise<FileRevision> {
  const headers: Record<string, string> =
    base === null ? { "If-None-Match": "*" } : { "If-Match": `"${base}"` };
  headers["Content-Type"] = "text/plain; charset=utf-8";
  const query = new URLSearchParams({ message: "edited as text" });
  const url = `${fileUrl(workspace, path)}?${query.toString()}`;
  const response = await send("PUT", url, { body: text, headers });
  return (await response.json()) as FileRevision;
}

/** The backend's reading of `text` as the file `path` (roadmaps, paths and queries in the
 * layout of the environment `env`): a parse error is an answer, not a rejection. */
export async function checkText(
  workspace: string,
  path: string,
  text: string,
  env: string | null,
  signal: AbortSignal,
): Promise<CheckTextResponse> {
  const json: Schema<"CheckTextRequest"> = { path, text, env };
  const url = `${API}/workspaces/${encodeURIComponent(workspace)}/check-text`;
  return (await send("POST", url, { json, signal })).json() as Promise<CheckTextResponse>;
}
