/** The REST calls the viewer makes, typed by the shared schema. */
import type {
  FileRevision,
  FileState,
  LoginRequest,
  Me,
  Schema,
  SceneDocument,
  Workspace,
} from "@vizmo/shared-schema";
import {
  parseMesh,
  parsePathFrames,
  parseRoadmap,
  parseRoadmapConfigs,
  parseRoadmapIntermediates,
  parseRoadmapValidity,
  type MeshBuffer,
  type PathFramesBuffer,
  type RoadmapBuffer,
  type RoadmapConfigsBuffer,
  type RoadmapIntermediatesBuffer,
  type RoadmapValidityBuffer,
} from "./buffers";
import { API, csrfHeaders, errorOf, getBuffer, getJson, send, sendJson } from "./http";

export type SceneResponse = Schema<"SceneResponse">;
export type SceneFiles = Schema<"SceneFiles">;
export type PathValidity = Schema<"PathValidity">;

export const login = (body: LoginRequest): Promise<Me> =>
  sendJson("POST", `${API}/auth/login`, body);
export const logout = async (): Promise<void> => {
  await send("POST", `${API}/auth/logout`);
};
export const me = (): Promise<Me> => getJson(`${API}/auth/me`);
export const listWorkspaces = (): Promise<Workspace[]> => getJson(`${API}/workspaces`);
export const getWorkspace = (id: string): Promise<Workspace> =>
  getJson(`${API}/workspaces/${encodeURIComponent(id)}`);
export const createWorkspace = (name: string): Promise<Workspace> =>
  sendJson("POST", `${API}/workspaces`, { name });
export const listFiles = (id: string): Promise<FileRevision[]> =>
  getJson(`${API}/workspaces/${encodeURIComponent(id)}/files`);

/** The files a scene shows; omitted ones are not shown (all omitted: the saved scene). */
export interface Opened {
  env?: string | null;
  map?: string | null;
  path?: string | null;
  query?: string | null;
}

export function openedQuery(opened: Opened): string {
  const params = new URLSearchParams();
  for (const key of ["env", "map", "path", "query"] as const) {
    const value = opened[key];
    if (value) params.set(key, value);
  }
  return params.toString();
}

export const getScene = (
  id: string,
  opened: Opened,
  signal?: AbortSignal,
): Promise<SceneResponse> =>
  getJson(`${API}/workspaces/${encodeURIComponent(id)}/scene?${openedQuery(opened)}`, signal);

export const getPathValidity = (
  id: string,
  files: SceneFiles,
  signal?: AbortSignal,
): Promise<PathValidity> =>
  getJson(
    `${API}/workspaces/${encodeURIComponent(id)}/scene/path-validity?${openedQuery(files)}`,
    signal,
  );

export const getRoadmapValidity = async (
  id: string,
  files: SceneFiles,
): Promise<RoadmapValidityBuffer> =>
  parseRoadmapValidity(
    await getBuffer(
      `${API}/workspaces/${encodeURIComponent(id)}/buffers/roadmap-validity?${openedQuery({ env: files.env, map: files.map ?? null })}`,
    ),
  );

/** Body matrices (16 numbers each, column-major) of robot configurations. */
export interface Kinematics {
  bodies: string[];
  matrices: number[][][];
}

export const kinematics = (
  id: string,
  env: string,
  robots: Record<string, number[][]>,
): Promise<Kinematics> =>
  sendJson("POST", `${API}/workspaces/${encodeURIComponent(id)}/compute/kinematics`, {
    env,
    robots,
  });

/** Everything a scene draws: the document and its buffers, parsed. */
export interface LoadedScene {
  workspace: string;
  files: SceneFiles;
  /** Each file shown: its revision and unsaved edits. */
  states: FileState[];
  version: string;
  document: SceneDocument;
  meshes: Map<string, MeshBuffer>;
  roadmap: RoadmapBuffer | null;
  roadmapConfigs: RoadmapConfigsBuffer | null;
  /** The polylines of edges through intermediate configurations, if the roadmap has any. */
  intermediates: RoadmapIntermediatesBuffer | null;
  path: PathFramesBuffer | null;
  /** Bytes of the binary buffers fetched. */
  bytes: number;
}

/** A scene's document with the URLs of its buffers: from the scene route, or posted to the
 * render page (where buffer URLs may be `data:` URLs). */
export type SceneSource = Pick<SceneResponse, "document" | "buffers"> &
  Partial<Pick<SceneResponse, "files" | "version" | "states">>;

export async function loadBuffers(
  workspace: string,
  source: SceneSource,
  signal?: AbortSignal,
): Promise<LoadedScene> {
  let bytes = 0;
  const fetchBuffer = async <T>(url: string, parse: (b: ArrayBuffer) => T): Promise<T> => {
    const buffer = await getBuffer(url, signal);
    bytes += buffer.byteLength;
    return parse(buffer);
  };
  const { buffers } = source;
  const [meshes, roadmap, roadmapConfigs, intermediates, path] = await Promise.all([
    Promise.all(
      Object.entries(buffers.meshes).map(
        async ([key, url]) => [key, await fetchBuffer(url, parseMesh)] as const,
      ),
    ),
    buffers.roadmap ? fetchBuffer(buffers.roadmap, parseRoadmap) : null,
    buffers.roadmap_configs ? fetchBuffer(buffers.roadmap_configs, parseRoadmapConfigs) : null,
    buffers.roadmap_intermediates
      ? fetchBuffer(buffers.roadmap_intermediates, parseRoadmapIntermediates)
      : null,
    buffers.path ? fetchBuffer(buffers.path, parsePathFrames) : null,
  ]);
  return {
    workspace,
    files: source.files ?? { env: "" },
    states: source.states ?? [],
    version: source.version ?? "",
    document: source.document,
    meshes: new Map(meshes),
    roadmap,
    roadmapConfigs,
    intermediates,
    path,
    bytes,
  };
}

export async function loadScene(
  id: string,
  opened: Opened,
  signal?: AbortSignal,
): Promise<LoadedScene> {
  return loadBuffers(id, await getScene(id, opened, signal), signal);
}

/** Uploads files (their relative paths kept), reporting the fraction sent. */
export function uploadFiles(
  id: string,
  files: readonly File[],
  onProgress: (fraction: number) => void,
): Promise<FileRevision[]> {
  const form = new FormData();
  for (const file of files) form.append("files", file, file.webkitRelativePath || file.name);
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open("POST", `${API}/workspaces/${encodeURIComponent(id)}/files`);
    for (const [key, value] of Object.entries(csrfHeaders("POST")))
      xhr.setRequestHeader(key, value);
    xhr.upload.onprogress = (event) => {
      if (event.lengthComputable) onProgress(event.loaded / event.total);
    };
    xhr.onerror = () => reject(new Error("the upload failed: no connection"));
    xhr.onload = () => {
      const response = new Response(xhr.response as string, { status: xhr.status });
      if (xhr.status >= 200 && xhr.status < 300) {
        onProgress(1);
        resolve(response.json() as Promise<FileRevision[]>);
      } else {
        errorOf(response).then(reject, reject);
      }
    };
    xhr.send(form);
  });
}

export type RoadmapNodeInfo = Schema<"RoadmapNodeInfo">;
export type RoadmapEdgeInfo = Schema<"RoadmapEdgeInfo">;

const roadmapQuery = (files: SceneFiles, row: number): string =>
  `${openedQuery({ env: files.env, map: files.map ?? null })}&row=${row}`;

export const getRoadmapNode = (
  id: string,
  files: SceneFiles,
  row: number,
): Promise<RoadmapNodeInfo> =>
  getJson(
    `${API}/workspaces/${encodeURIComponent(id)}/scene/roadmap-node?${roadmapQuery(files, row)}`,
  );

export const getRoadmapEdge = (
  id: string,
  files: SceneFiles,
  row: number,
): Promise<RoadmapEdgeInfo> =>
  getJson(
    `${API}/workspaces/${encodeURIComponent(id)}/scene/roadmap-edge?${roadmapQuery(files, row)}`,
  );

/** Every scene body's pose along a roadmap edge, by the local planner's interpolation. */
export const getEdgeFrames = async (
  id: string,
  files: SceneFiles,
  row: number,
): Promise<PathFramesBuffer> =>
  parsePathFrames(
    await getBuffer(
      `${API}/workspaces/${encodeURIComponent(id)}/buffers/edge-frames?${roadmapQuery(files, row)}`,
    ),
  );
