/** What the render-only page draws: workspace files (in the URL or posted) or a posted scene
 * document with its buffer URLs, and how to frame and size the picture. */
import type { CameraState, PresetView } from "../scene/camera";
import type { SceneSource } from "../api/workspace";
import type { MovieFormat } from "../scene/movie";

/** A movie instead of a picture: movie frame i shows path frame `frames[i]`. */
export interface MovieRequest {
  format: MovieFormat;
  fps: number;
  frames: number[];
  /** One camera per movie frame (a camera that follows the robot); the request's throughout
   * when absent. */
  cameras?: CameraState[];
  /** 4x multisampling (default true). */
  antialias?: boolean;
}

export interface RenderRequest {
  /** The workspace whose files (or whose kinematics, for query markers) are used. */
  workspace?: string;
  files?: { env?: string | null; map?: string | null; path?: string | null; query?: string | null };
  /** A scene given whole instead of by files. */
  scene?: SceneSource;
  /** What the scene is (a digest of it): the page keeps the last one it loaded, and draws
   * another view of the same without loading it again. */
  sceneKey?: string;
  width: number;
  height: number;
  /** The path frame the robots stand at (default 0). */
  frame?: number;
  camera?: PresetView | CameraState;
  ghosts?: boolean;
  ghostEvery?: number;
  roadmap?: boolean;
  labels?: boolean;
  grid?: boolean;
  /** "#rrggbb". */
  background?: string;
  movie?: MovieRequest;
}

const PRESETS = new Set(["front", "back", "left", "right", "top", "bottom", "iso"]);
export const DEFAULT_SIZE = { width: 1280, height: 720 };
export const MAX_SIDE = 8192;

function flag(params: URLSearchParams, name: string): boolean | undefined {
  const value = params.get(name);
  return value === null ? undefined : value !== "0" && value !== "false";
}

function side(value: string | null, fallback: number): number {
  const n = value === null ? fallback : Number(value);
  if (!Number.isInteger(n) || n < 1 || n > MAX_SIDE)
    throw new Error(`a size must be a whole number of pixels from 1 to ${MAX_SIDE}, got ${value}`);
  return n;
}

/** The request of a URL's query: ?workspace=&env=&map=&path=&query=&width=&height=&frame=&camera=&ghosts=&roadmap=&labels=&grid=&background= */
export function requestFromQuery(search: string): RenderRequest | null {
  const params = new URLSearchParams(search);
  const workspace = params.get("workspace");
  if (workspace === null) return null;
  const request: RenderRequest = {
    workspace,
    files: {
      env: params.get("env"),
      map: params.get("map"),
      path: params.get("path"),
      query: params.get("query"),
    },
    width: side(params.get("width"), DEFAULT_SIZE.width),
    height: side(params.get("height"), DEFAULT_SIZE.height),
  };
  const frame = params.get("frame");
  if (frame !== null) {
    const n = Number(frame);
    if (!Number.isInteger(n) || n < 0)
      throw new Error(`frame must be a whole number from 0, got ${frame}`);
    request.frame = n;
  }
  const camera = params.get("camera");
  if (camera !== null) {
    if (!PRESETS.has(camera))
      throw new Error(`camera must be one of ${[...PRESETS].join(", ")}, got ${camera}`);
    request.camera = camera as PresetView;
  }
  const ghostEvery = params.get("ghostEvery");
  if (ghostEvery !== null) request.ghostEvery = Number(ghostEvery);
  const background = params.get("background");
  if (background !== null)
    request.background = background.startsWith("#") ? background : `#${background}`;
  for (const name of ["ghosts", "roadmap", "labels", "grid"] as const) {
    const value = flag(params, name);
    if (value !== undefined) request[name] = value;
  }
  return request;
}
