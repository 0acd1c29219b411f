/** The REST calls of editing: an edit applied to its file's draft, the draft saved or
 * discarded, the environment model edits start from, and the checks made while dragging. */
import type {
  AppliedEdit,
  EditRequest,
  FileRevision,
  MultiBody,
  SaveRequest,
  Schema,
} from "@vizmo/shared-schema";
import { API, send, sendJson, getJson } from "./http";
import { openedQuery, type PathValidity, type SceneFiles } from "./workspace";

export type EnvironmentModel = Schema<"Environment">;
export type CollisionResponse = Schema<"CollisionResponse">;

const base = (id: string): string => `${API}/workspaces/${encodeURIComponent(id)}`;

export const postEdit = (id: string, request: EditRequest): Promise<AppliedEdit> =>
  sendJson("POST", `${base(id)}/edits`, request);

export const saveEdits = (id: string, request: SaveRequest): Promise<FileRevision> =>
  sendJson("POST", `${base(id)}/edits/save`, request);

export const discardEdits = async (id: string, path: string): Promise<void> => {
  await send("POST", `${base(id)}/edits/discard?${new URLSearchParams({ path }).toString()}`);
};

export const getEnvironment = (
  id: string,
  env: string,
  signal?: AbortSignal,
): Promise<EnvironmentModel> =>
  getJson(`${base(id)}/scene/environment?${openedQuery({ env })}`, signal);

/** Multibody index -> a multibody in place of the environment's, for one check. */
export type Overlay = Record<string, MultiBody>;

/** Robot (or moving obstacle) index -> its configuration rows. */
export type ConfigRows = Record<string, number[][]>;

/** One configuration each (a path frame's) as rows of one. */
export function asRows(configs: Record<string, number[]>): ConfigRows {
  return Object.fromEntries(Object.entries(configs).map(([k, c]) => [k, [c]]));
}

export const checkCollision = (
  id: string,
  env: string,
  robots: ConfigRows,
  multibodies: Overlay = {},
  obstacles: ConfigRows = {},
): Promise<CollisionResponse> =>
  sendJson("POST", `${base(id)}/compute/collision`, { env, robots, multibodies, obstacles });

export const checkPathWith = (
  id: string,
  files: SceneFiles,
  multibodies: Overlay,
): Promise<PathValidity> =>
  sendJson("POST", `${base(id)}/scene/path-validity`, { ...files, multibodies });

export type PathFrame = Schema<"PathFrame">;
export type ObstaclePath = Schema<"ObstaclePath">;

/** A moving obstacle's own frames in the path (none: it stands at rest). */
export const getObstaclePath = (
  id: string,
  files: SceneFiles,
  obstacle: number,
  signal?: AbortSignal,
): Promise<ObstaclePath> =>
  getJson(
    `${base(id)}/scene/obstacle-path?${openedQuery({ env: files.env, path: files.path ?? null })}&obstacle=${obstacle}`,
    signal,
  );

export const getPathFrame = (
  id: string,
  files: SceneFiles,
  frame: number,
  signal?: AbortSignal,
): Promise<PathFrame> =>
  getJson(
    `${base(id)}/scene/path-frame?${openedQuery({ env: files.env, path: files.path ?? null })}&frame=${frame}`,
    signal,
  );
