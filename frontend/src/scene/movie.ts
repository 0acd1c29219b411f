import {
  BufferTarget,
  CanvasSource,
  Mp4OutputFormat,
  Output,
  Quality,
  WebMOutputFormat,
  getEncodableVideoCodecs,
  getFirstEncodableVideoCodec,
  type VideoCodec,
} from "mediabunny";

export type MovieFormat = "mp4" | "webm";

export interface MovieOptions {
  format: MovieFormat;
  /** Rounded to even numbers, see {@link movieSize}. */
  width: number;
  height: number;
  fps: number;
  frames: number;
  /** Bits per second; mediabunny's "high" quality for the size and codec when unset. */
  bitrate?: number;
  /** The codecs that may encode it, best first; by default {@link containerCodecs}. */
  codecs?: VideoCodec[];
  signal?: AbortSignal;
  onProgress?: (done: number, total: number) => void;
  /**
   * Draws frame `index` on `canvas` at its size. A WebGL canvas is captured right after this
   * returns, so render last and synchronously (or use `preserveDrawingBuffer`).
   */
  drawFrame: (index: number) => void | Promise<void>;
  canvas: HTMLCanvasElement | OffscreenCanvas;
}

/** Tried in this order: H.264 plays everywhere, but not every Chromium build can encode it. */
const PREFERRED_CODECS: VideoCodec[] = ["avc", "vp9", "av1", "vp8"];

function outputFormat(format: MovieFormat): Mp4OutputFormat | WebMOutputFormat {
  return format === "mp4"
    ? new Mp4OutputFormat({ fastStart: "in-memory" })
    : new WebMOutputFormat();
}

/** The preferred codecs that the container can hold, in order of preference. */
export function containerCodecs(format: MovieFormat): VideoCodec[] {
  const supported = outputFormat(format).getSupportedVideoCodecs();
  return PREFERRED_CODECS.filter((codec) => supported.includes(codec));
}

/** Rounds a side to the nearest even number of at least 2: H.264 (4:2:0) and most encoders need it. */
export function evenSize(side: number): number {
  if (!(side > 0) || !Number.isFinite(side)) throw new RangeError(`Invalid movie size ${side}`);
  return Math.max(2, 2 * Math.round(side / 2));
}

/** The size a movie of width×height is recorded at: both sides rounded to even numbers. */
export function movieSize(width: number, height: number): { width: number; height: number } {
  return { width: evenSize(width), height: evenSize(height) };
}

/** Timestamp and duration of each frame, in seconds. */
export function frameTimes(frames: number, fps: number): { timestamp: number; duration: number }[] {
  if (!Number.isInteger(frames) || frames < 1)
    throw new RangeError(`Invalid frame count ${frames}`);
  if (!(fps > 0) || !Number.isFinite(fps)) throw new RangeError(`Invalid frame rate ${fps}`);
  return Array.from({ length: frames }, (_, i) => ({ timestamp: i / fps, duration: 1 / fps }));
}

/** `base` with characters that file systems reject replaced, and the format's extension. */
export function movieFileName(base: string, format: MovieFormat): string {
  const name = base.replace(/[\u0000-\u001f/\\:*?"<>|]+/g, "_").trim();
  return `${name || "movie"}.${format}`;
}

function movieQuality(bitrate: number | undefined): Quality {
  return bitrate === undefined ? new Quality("high") : new Quality({ bitrate });
}

/** The codecs this browser can encode into the container at that size, best first. */
export async function encodableCodecs(
  format: MovieFormat,
  width: number,
  height: number,
): Promise<VideoCodec[]> {
  return getEncodableVideoCodecs(containerCodecs(format), {
    ...movieSize(width, height),
    quality: movieQuality(undefined),
  });
}

function abortError(): DOMException {
  return new DOMException("Movie recording was aborted", "AbortError");
}

/**
 * Records `frames` frames, each drawn by `drawFrame` and stamped i/fps, into an MP4 or WebM movie
 * with the first codec the browser can encode (see {@link encodableCodecs}). Width and height are
 * rounded to even numbers ({@link movieSize}), and the canvas is resized to that before the first
 * frame if it differs. Throws an AbortError DOMException when `signal` aborts.
 */
export async function recordMovie(options: MovieOptions): Promise<Blob> {
  const { format, fps, frames, signal, onProgress, drawFrame, canvas } = options;
  const times = frameTimes(frames, fps);
  const { width, height } = movieSize(options.width, options.height);
  const quality = movieQuality(options.bitrate);
  const candidates = options.codecs ?? containerCodecs(format);
  const codec = await getFirstEncodableVideoCodec(candidates, {
    width,
    height,
    frameRate: fps,
    quality,
  });
  if (!codec) {
    throw new Error(
      `This browser cannot encode ${format.toUpperCase()} video at ${width}×${height} ` +
        `with any of ${candidates.join(", ")}`,
    );
  }
  if (canvas.width !== width || canvas.height !== height) {
    canvas.width = width;
    canvas.height = height;
  }

  const target = new BufferTarget();
  const output = new Output({ format: outputFormat(format), target });
  const source = new CanvasSource(canvas, { codec, quality });
  output.addVideoTrack(source, { frameRate: fps });
  try {
    await output.start();
    for (const [index, time] of times.entries()) {
      if (signal?.aborted) throw abortError();
      await drawFrame(index);
      await source.add(time.timestamp, time.duration);
      onProgress?.(index + 1, frames);
    }
    if (signal?.aborted) throw abortError();
    await output.finalize();
  } catch (error) {
    await output.cancel();
    throw error;
  }
  if (!target.buffer) throw new Error("The movie output produced no data");
  return new Blob([target.buffer], { type: output.format.mimeType });
}
