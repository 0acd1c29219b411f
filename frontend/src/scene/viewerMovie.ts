/** A movie of what a viewer shows: each movie frame poses the path at one of its frames and,
 * when cameras are given, looks through its own camera; rendered offscreen at the movie's size
 * (labels drawn in) and encoded by {@link recordMovie}. The path player and the camera are
 * left as they were. */
import type { VideoCodec } from "mediabunny";
import type { CameraState } from "./camera";
import { movieSize, recordMovie, type MovieFormat } from "./movie";
import type { Viewer } from "./viewer";

export interface ViewerMovieOptions {
  format: MovieFormat;
  width: number;
  height: number;
  fps: number;
  /** The path frame of each movie frame, in order. */
  frames: readonly number[];
  /** The camera of each movie frame, as many as frames; the viewer's own throughout if absent. */
  cameras?: readonly CameraState[];
  bitrate?: number;
  /** 4x multisampling (the default); without it a frame takes about 0.75 of the time on a
   * software GL. */
  antialias?: boolean;
  /** The codecs that may encode it, best first (the container's, by default). */
  codecs?: VideoCodec[];
  /** Keep the capture's render target after the movie, for a caller that draws at this size
   * again (the server's render page). */
  keepTarget?: boolean;
  signal?: AbortSignal;
  onProgress?: (done: number, total: number) => void;
}

export async function recordViewerMovie(
  viewer: Viewer,
  options: ViewerMovieOptions,
): Promise<Blob> {
  const { frames, cameras } = options;
  if (cameras !== undefined && cameras.length !== frames.length)
    throw new RangeError(`${frames.length} movie frames but ${cameras.length} cameras`);
  const size = movieSize(options.width, options.height);
  const canvas = document.createElement("canvas");
  canvas.width = size.width;
  canvas.height = size.height;
  const context = canvas.getContext("2d")!;
  const wasAt = viewer.player.frame;
  const camera = viewer.camera().state();
  const samples = (options.antialias ?? true) ? 4 : 0;
  try {
    return await recordMovie({
      format: options.format,
      ...size,
      fps: options.fps,
      frames: frames.length,
      bitrate: options.bitrate,
      codecs: options.codecs,
      signal: options.signal,
      onProgress: options.onProgress,
      canvas,
      drawFrame: (index) => {
        viewer.control((p) => (p.pause(), p.go(frames[index]!)));
        const seen = cameras?.[index];
        if (seen !== undefined) viewer.restoreCamera(seen);
        const keep = index < frames.length - 1 || (options.keepTarget ?? false);
        context.putImageData(viewer.pixels(size.width, size.height, { samples, keep }), 0, 0);
      },
    });
  } finally {
    viewer.control((p) => p.go(wasAt));
    if (cameras !== undefined) viewer.restoreCamera(camera);
  }
}
