/**
 * The render-only page (/render): no UI, one view sized to the request. It draws a scene named
 * in the URL at once, and offers `window.__vizmoRender(request)` for a posted request, which
 * resolves with the PNG (or, for a movie request, the MP4 or WebM) as a data URL; the
 * server-side snapshot renderer keeps such pages warm.
 * `document.body.dataset.state` says "ready" (waiting), "drawn" or "error".
 */
import { errorText } from "../api/http";
import { loadBuffers, loadScene, type LoadedScene } from "../api/workspace";
import { BACKGROUND_COLOR, hexToRgb } from "../scene/colors";
import { installTestHook } from "../scene/testHook";
import { Viewer } from "../scene/viewer";
import { queryMarkers } from "../api/queryMarkers";
import type { VideoCodec } from "mediabunny";
import { pixelsToPng } from "../scene/capture";
import type { MovieFormat } from "../scene/movie";
import { recordViewerMovie } from "../scene/viewerMovie";
import { requestFromQuery, type RenderRequest } from "./request";

declare global {
  interface Window {
    __vizmoRender?: (request: RenderRequest) => Promise<string>;
  }
}

const container = document.getElementById("view")!;
const viewer = new Viewer(container);
let error: string | null = null;
let bufferBytes = 0;
installTestHook((query) => ({
  ...viewer.stats(),
  bufferBytes,
  timings: {},
  movie: null,
  error,
  nodesOnScreen: viewer.nodesOnScreen(query.nodes ?? []),
  bodyPositions: viewer.bodyPositions(query.bodies ?? []),
  gizmoAt: viewer.gizmoOnScreen(),
  gizmoDirections: viewer.gizmoDirections(),
  cspace: null,
}));

async function sceneOf(request: RenderRequest): Promise<LoadedScene> {
  if (request.scene !== undefined) return loadBuffers(request.workspace ?? "", request.scene);
  if (request.workspace === undefined)
    throw new Error("a render request names a workspace or gives a scene");
  return loadScene(request.workspace, request.files ?? {});
}

function blobToDataUrl(blob: Blob): Promise<string> {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(reader.result as string);
    reader.onerror = () => reject(reader.error);
    reader.readAsDataURL(blob);
  });
}

/** What the server's movies promise: H.264 in an MP4 (it plays everywhere), VP9 or VP8 in a
 * WebM; never another codec in their place. */
const SERVER_CODECS: Record<MovieFormat, VideoCodec[]> = { mp4: ["avc"], webm: ["vp9", "vp8"] };

/** The `sceneKey` of the scene the view holds: a request for another view of it (a frame, a
 * camera, a size) is drawn without loading it again. */
let loadedKey: string | null = null;

async function load(request: RenderRequest): Promise<void> {
  loadedKey = null;
  const scene = await sceneOf(request);
  bufferBytes = scene.bytes;
  viewer.load(scene);
  if (request.workspace && scene.document.queries.length > 0 && scene.files.env) {
    viewer.setQueryMarkers(await queryMarkers(request.workspace, scene.files.env, scene.document));
  }
  loadedKey = request.sceneKey ?? null;
}

async function render(request: RenderRequest): Promise<string> {
  container.style.width = `${request.width}px`;
  container.style.height = `${request.height}px`;
  viewer.resize();
  const again = request.sceneKey !== undefined && request.sceneKey === loadedKey;
  if (!again) await load(request);
  viewer.setLayerVisible("roadmap", request.roadmap ?? true);
  viewer.setGhosts({ show: request.ghosts ?? true, every: request.ghostEvery ?? 10 });
  viewer.setHelpers({ grid: request.grid ?? true });
  viewer.setQueryColors({}, request.labels ?? true);
  viewer.setBackground(
    request.background === undefined ? BACKGROUND_COLOR : hexToRgb(request.background),
  );
  viewer.control((p) => p.go(request.frame ?? 0));
  if (typeof request.camera === "string") viewer.presetView(request.camera);
  else if (request.camera !== undefined) viewer.restoreCamera(request.camera);
  else if (again) viewer.presetView("iso"); // the fit that loading gives
  const drawn =
    request.movie === undefined
      ? await pixelsToPng(viewer.pixels(request.width, request.height, { keep: true }))
      : await recordViewerMovie(viewer, {
          ...request.movie,
          width: request.width,
          height: request.height,
          codecs: SERVER_CODECS[request.movie.format],
          keepTarget: true,
        });
  document.body.dataset["state"] = "drawn";
  return blobToDataUrl(drawn);
}

/** Requests draw one at a time, each on the one view. */
let queue: Promise<unknown> = Promise.resolve();

function guarded(request: RenderRequest): Promise<string> {
  const drawn = queue.then(() => attempt(request));
  queue = drawn.catch(() => undefined);
  return drawn;
}

async function attempt(request: RenderRequest): Promise<string> {
  try {
    error = null;
    return await render(request);
  } catch (e) {
    error = errorText(e);
    document.body.dataset["state"] = "error";
    throw new Error(error);
  }
}

window.__vizmoRender = guarded;
document.body.dataset["state"] = "ready";
try {
  const fromUrl = requestFromQuery(location.search);
  // Without a request in the URL, the page serves posted requests, whose pictures are drawn
  // offscreen only.
  viewer.drawsOnScreen = fromUrl !== null;
  if (fromUrl !== null) guarded(fromUrl).catch(() => undefined);
} catch (e) {
  error = errorText(e);
  document.body.dataset["state"] = "error";
}
