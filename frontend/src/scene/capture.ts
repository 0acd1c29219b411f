import * as THREE from "three";

/** A rectangle in CSS pixels of the on-screen canvas, origin top left. */
export interface Region {
  x: number;
  y: number;
  width: number;
  height: number;
}

export interface Size {
  width: number;
  height: number;
}

/** The arguments of `camera.setViewOffset`. */
export interface ViewOffset {
  fullWidth: number;
  fullHeight: number;
  x: number;
  y: number;
  width: number;
  height: number;
}

/**
 * Scales width×height down, keeping its aspect, so that neither side exceeds `maxSize` (the
 * renderer's `capabilities.maxTextureSize`), and rounds to whole pixels of at least 1.
 */
export function clampResolution(width: number, height: number, maxSize: number): Size {
  if (!(width > 0 && height > 0 && maxSize >= 1) || !Number.isFinite(width * height)) {
    throw new RangeError(`Invalid resolution ${width}×${height} (max ${maxSize})`);
  }
  const scale = Math.min(1, maxSize / width, maxSize / height);
  const side = (n: number) => Math.max(1, Math.min(maxSize, Math.round(n * scale)));
  return { width: side(width), height: side(height) };
}

/**
 * Puts a dragged rectangle (which may have a negative width or height when dragged up or left)
 * into its positive form and clips it to the view; null when nothing of it is left.
 */
export function normalizeRegion(region: Region, view: Size): Region | null {
  const clip = (v: number, max: number) => Math.min(Math.max(v, 0), max);
  const x0 = clip(Math.min(region.x, region.x + region.width), view.width);
  const x1 = clip(Math.max(region.x, region.x + region.width), view.width);
  const y0 = clip(Math.min(region.y, region.y + region.height), view.height);
  const y1 = clip(Math.max(region.y, region.y + region.height), view.height);
  return x1 > x0 && y1 > y0 ? { x: x0, y: y0, width: x1 - x0, height: y1 - y0 } : null;
}

/**
 * The view offset that renders `region` of the view (the whole view by default) into an image of
 * the given aspect (width / height). The region's vertical extent is kept and its horizontal one
 * is widened or narrowed about its centre, so an image whose aspect differs from the view's shows
 * the same vertical field, undistorted. Assumes the camera's own aspect is the view's.
 */
export function viewOffset(view: Size, aspect: number, region?: Region): ViewOffset {
  const r = region ? normalizeRegion(region, view) : { x: 0, y: 0, ...view };
  if (!r) throw new RangeError("The capture region is empty");
  const width = r.height * aspect;
  return {
    fullWidth: view.width,
    fullHeight: view.height,
    x: r.x + (r.width - width) / 2,
    y: r.y,
    width,
    height: r.height,
  };
}

/** Copies RGBA rows into top-down order: WebGL reads pixels bottom row first. */
export function flipRows(
  pixels: Uint8Array | Uint8ClampedArray,
  width: number,
  height: number,
): Uint8ClampedArray<ArrayBuffer> {
  const rowBytes = width * 4;
  if (pixels.length !== rowBytes * height) {
    throw new RangeError(`Expected ${rowBytes * height} bytes, got ${pixels.length}`);
  }
  const out = new Uint8ClampedArray(pixels.length);
  for (let y = 0; y < height; y++) {
    out.set(pixels.subarray(y * rowBytes, (y + 1) * rowBytes), (height - 1 - y) * rowBytes);
  }
  return out;
}

/** A render target kept for the next capture of the same size, for a caller that captures
 * the same size again and again (a movie, the server's render page): allocating a
 * multisampled target costs a software GL about a tenth of a frame. One per renderer, and
 * only when asked for, as it holds its memory until the next capture (150 MB at 2560x1600). */
const targets = new WeakMap<THREE.WebGLRenderer, THREE.WebGLRenderTarget>();

function captureTarget(
  renderer: THREE.WebGLRenderer,
  size: Size,
  samples: number,
  keep: boolean,
): THREE.WebGLRenderTarget {
  const kept = targets.get(renderer);
  if (
    kept !== undefined &&
    kept.width === size.width &&
    kept.height === size.height &&
    kept.samples === samples &&
    kept.texture.colorSpace === renderer.outputColorSpace
  )
    return kept;
  kept?.dispose();
  targets.delete(renderer);
  const target = new THREE.WebGLRenderTarget(size.width, size.height, { samples });
  target.texture.colorSpace = renderer.outputColorSpace;
  if (keep) targets.set(renderer, target);
  return target;
}

/** How {@link renderToPixels} captures. */
export interface CaptureOptions {
  /** The part of the view, in CSS pixels of the on-screen view, to render (all of it). */
  region?: Region;
  /** The on-screen view's size (the renderer's). */
  viewSize?: Size;
  /** Multisampling: 4 by default; 0, none, about 0.75 of the time on a software GL. */
  samples?: number;
  /** Keep the render target for the next capture of this size (see `targets`); without it,
   * no target is held after the capture. */
  keep?: boolean;
}

/**
 * Renders the scene offscreen at width×height (clamped to the largest texture size) and returns
 * its pixels: `region` selects the part of the view to render at that full resolution (see
 * {@link CaptureOptions}). The screen, the camera's projection and the renderer's target are
 * left as they were.
 *
 * three.js writes linear colour into render targets; a target in the renderer's output colour
 * space (sRGB: an SRGB8_ALPHA8 buffer) has the GPU encode it on write, so the pixels read back
 * equal the screen's. Tone mapping, though, is applied only on screen (three r187), so captures
 * match exactly only with `renderer.toneMapping` left at NoToneMapping.
 */
export function renderToPixels(
  renderer: THREE.WebGLRenderer,
  scene: THREE.Scene,
  camera: THREE.PerspectiveCamera | THREE.OrthographicCamera,
  width: number,
  height: number,
  { region, viewSize, samples = 4, keep = false }: CaptureOptions = {},
): ImageData {
  const size = clampResolution(width, height, renderer.capabilities.maxTextureSize);
  const view = viewSize ?? renderer.getSize(new THREE.Vector2());
  const offset = viewOffset(
    { width: view.width, height: view.height },
    size.width / size.height,
    region,
  );
  const target = captureTarget(renderer, size, samples, keep);
  const pixels = new Uint8Array(size.width * size.height * 4);
  const previousTarget = renderer.getRenderTarget();
  const previousFace = renderer.getActiveCubeFace();
  const previousLevel = renderer.getActiveMipmapLevel();
  const previousView = camera.view ? { ...camera.view } : null;
  try {
    camera.setViewOffset(
      offset.fullWidth,
      offset.fullHeight,
      offset.x,
      offset.y,
      offset.width,
      offset.height,
    );
    renderer.setRenderTarget(target);
    renderer.clear();
    renderer.render(scene, camera);
    renderer.readRenderTargetPixels(target, 0, 0, size.width, size.height, pixels);
  } finally {
    if (previousView?.enabled) {
      const v = previousView;
      camera.setViewOffset(v.fullWidth, v.fullHeight, v.offsetX, v.offsetY, v.width, v.height);
    } else {
      camera.clearViewOffset();
    }
    renderer.setRenderTarget(previousTarget, previousFace, previousLevel);
    if (!keep) {
      if (targets.get(renderer) === target) targets.delete(renderer);
      target.dispose();
    }
  }
  return new ImageData(flipRows(pixels, size.width, size.height), size.width, size.height);
}

/** Encodes pixels as PNG, off the DOM where OffscreenCanvas exists. */
export async function pixelsToPng(image: ImageData): Promise<Blob> {
  if (typeof OffscreenCanvas !== "undefined") {
    const canvas = new OffscreenCanvas(image.width, image.height);
    const context = canvas.getContext("2d");
    if (context) {
      context.putImageData(image, 0, 0);
      return canvas.convertToBlob({ type: "image/png" });
    }
  }
  const canvas = document.createElement("canvas");
  canvas.width = image.width;
  canvas.height = image.height;
  const context = canvas.getContext("2d");
  if (!context) throw new Error("No 2D canvas context to encode the PNG");
  context.putImageData(image, 0, 0);
  return new Promise((resolve, reject) =>
    canvas.toBlob(
      (blob) => (blob ? resolve(blob) : reject(new Error("PNG encoding failed"))),
      "image/png",
    ),
  );
}

/** Saves a blob as a file through the browser's download. */
export function downloadBlob(blob: Blob, filename: string): void {
  const url = URL.createObjectURL(blob);
  const link = document.createElement("a");
  link.href = url;
  link.download = filename;
  link.click();
  // Revoking at once can cancel the download in some browsers before it has read the blob.
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}
