/** Colors of roadmap components, role colors and gradients. Every RGB here is sRGB-encoded in
 * 0..1, as written in CSS hex and as a 2D canvas takes it; three.js vertex colors under color
 * management are linear, so convert them with `srgbToLinear` first. */

export type RGB = [number, number, number];

export type ComponentColoring = { mode: "random"; seed: number } | { mode: "single"; color: RGB };

export const DEFAULT_COLORING: ComponentColoring = { mode: "random", seed: 1 };

/** Clear color of the views (the C-space plot's; the 3D view's should match). */
export const BACKGROUND_COLOR: RGB = hexToRgb("#1b1d23");
/** Nodes and edges a path used. */
export const PATH_COLOR: RGB = hexToRgb("#00e5ff");
/** Invalid nodes and edges: a red-ish magenta, kept apart from the collision red. */
export const INVALID_COLOR: RGB = hexToRgb("#ff1a8c");
/** Colliding bodies. */
export const COLLISION_COLOR: RGB = hexToRgb("#ff0000");
export const SELECTION_COLOR: RGB = hexToRgb("#ffffff");
export const START_COLOR: RGB = hexToRgb("#2ecc40");
export const GOAL_COLOR: RGB = hexToRgb("#ff5a1f");
/** Waypoints between start and goal. */
export const WAYPOINT_COLOR: RGB = hexToRgb("#ffd600");

/** Random component colors keep at least this `colorDistance` from these. */
const AVOIDED: readonly RGB[] = [
  [0, 0, 0],
  BACKGROUND_COLOR,
  PATH_COLOR,
  INVALID_COLOR,
  COLLISION_COLOR,
  SELECTION_COLOR,
];
const AVOID_DISTANCE = 0.22;
const GOLDEN = 0.618033988749895;
/** Lightness levels: index 0 takes the first (most vivid); past the greedy colors, the levels
 * cycle by index so that hue neighbors differ in lightness. */
const LIGHTNESS = [0.52, 0.66, 0.4];
/** How many leading colors are chosen greedily for the largest mutual distance. */
const DISTINCT = 24;
const HUES = 48;
const distinct = new Map<number, RGB[]>();

/** Perceptually weighted ("redmean") RGB distance, 0 (same) to 1 (black to white). */
export function colorDistance(a: RGB, b: RGB): number {
  const r = (a[0] + b[0]) / 2;
  const dr = a[0] - b[0];
  const dg = a[1] - b[1];
  const db = a[2] - b[2];
  return Math.sqrt((2 + r) * dr * dr + 4 * dg * dg + (3 - r) * db * db) / 3;
}

export function hslToRgb(h: number, s: number, l: number): RGB {
  const hue = h - Math.floor(h);
  const a = s * Math.min(l, 1 - l);
  const f = (n: number): number => {
    const k = (n + hue * 12) % 12;
    return l - a * Math.max(-1, Math.min(k - 3, 9 - k, 1));
  };
  return [f(0), f(8), f(4)];
}

/** A uniform value in [0, 1) from (seed, index, salt), stateless so that a component's color
 * does not depend on how many components there are. */
function hashUnit(seed: number, index: number, salt: number): number {
  let h = Math.imul(seed | 0, 0x9e3779b1) ^ Math.imul(index | 0, 0x85ebca77) ^ salt;
  h = Math.imul(h ^ (h >>> 16), 0x7feb352d);
  h = Math.imul(h ^ (h >>> 15), 0x846ca68b);
  return ((h ^ (h >>> 16)) >>> 0) / 4294967296;
}

/** The first DISTINCT colors of a seed: a seeded, jittered set of candidate hues, saturations
 * and lightnesses away from the avoided colors; the first is the most vivid candidate at the
 * seeded start hue, each next the candidate farthest from all chosen and avoided colors. */
function distinctColors(seed: number): RGB[] {
  const cached = distinct.get(seed);
  if (cached !== undefined) return cached;
  const start = hashUnit(seed, -1, 0x51ed);
  const candidates: RGB[] = [];
  for (const l of LIGHTNESS) {
    for (const s of [0.9, 0.65]) {
      for (let k = 0; k < HUES; k++) {
        const jitter = (hashUnit(seed, candidates.length, 0x4e7) - 0.5) / HUES;
        const color = hslToRgb(start + k / HUES + jitter, s, l);
        if (!tooClose(color)) candidates.push(color);
      }
    }
  }
  const nearest = candidates.map((c) => Math.min(...AVOIDED.map((a) => colorDistance(c, a))));
  const chosen: RGB[] = [];
  let pick = 0;
  while (chosen.length < DISTINCT) {
    const color = candidates[pick]!;
    chosen.push(color);
    let far = -1;
    for (let k = 0; k < candidates.length; k++) {
      nearest[k] = Math.min(nearest[k]!, colorDistance(candidates[k]!, color));
      if (nearest[k]! > far) {
        far = nearest[k]!;
        pick = k;
      }
    }
  }
  distinct.set(seed, chosen);
  return chosen;
}

/** The random color of one component: greedily separated for the first DISTINCT, then
 * golden-ratio hue steps with seeded jitter, stepped on along the hue circle while near an
 * avoided color. */
export function randomComponentColor(index: number, seed: number): RGB {
  if (index < DISTINCT) return distinctColors(seed)[index]!;
  const l = LIGHTNESS[index % LIGHTNESS.length]!;
  const s = 0.65 + 0.25 * hashUnit(seed, index, 0x5a7);
  let h = hashUnit(seed, -1, 0x51ed) + index * GOLDEN + 0.04 * (hashUnit(seed, index, 0x4e7) - 0.5);
  let color = hslToRgb(h, s, l);
  for (let attempt = 0; attempt < 12 && tooClose(color); attempt++) {
    h += 0.083;
    color = hslToRgb(h, s, l);
  }
  return color;
}

function tooClose(color: RGB): boolean {
  for (const avoided of AVOIDED) if (colorDistance(color, avoided) < AVOID_DISTANCE) return true;
  return false;
}

/** (count, 3) color per component; overrides past `count` are ignored. */
export function componentPalette(
  count: number,
  coloring: ComponentColoring,
  overrides: ReadonlyMap<number, RGB>,
): Float32Array {
  const out = new Float32Array(3 * count);
  for (let c = 0; c < count; c++) {
    const rgb =
      coloring.mode === "single" ? coloring.color : randomComponentColor(c, coloring.seed);
    out[3 * c] = rgb[0];
    out[3 * c + 1] = rgb[1];
    out[3 * c + 2] = rgb[2];
  }
  for (const [c, rgb] of overrides) {
    if (c < 0 || c >= count || !Number.isInteger(c)) continue;
    out.set(rgb, 3 * c);
  }
  return out;
}

/** (N, 3) color of each node from its component's palette entry; nodes of components past the
 * palette get mid-grey, so a stale palette shows wrong colors rather than NaNs. */
export function nodeColors(
  components: Uint32Array,
  palette: Float32Array,
  out?: Float32Array,
): Float32Array {
  const n = components.length;
  const result = out ?? new Float32Array(3 * n);
  if (result.length < 3 * n)
    throw new RangeError(`nodeColors needs ${3 * n} floats, got ${result.length}`);
  const count = Math.floor(palette.length / 3);
  for (let i = 0, o = 0; i < n; i++, o += 3) {
    const c = components[i]!;
    if (c < count) {
      const p = 3 * c;
      result[o] = palette[p]!;
      result[o + 1] = palette[p + 1]!;
      result[o + 2] = palette[p + 2]!;
    } else {
      result[o] = result[o + 1] = result[o + 2] = 0.5;
    }
  }
  return result;
}

/** sRGB-encoded colors (any length) to linear, e.g. for three.js vertex colors. */
export function srgbToLinear(colors: Float32Array, out?: Float32Array): Float32Array {
  const result = out ?? new Float32Array(colors.length);
  for (let k = 0; k < colors.length; k++) {
    const v = colors[k]!;
    result[k] = v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4;
  }
  return result;
}

/** "#rgb" or "#rrggbb" (the "#" optional). */
export function hexToRgb(hex: string): RGB {
  const match = /^#?([0-9a-f]{3}|[0-9a-f]{6})$/i.exec(hex.trim());
  if (match === null) throw new Error(`not a hex color: ${JSON.stringify(hex)}`);
  let digits = match[1]!;
  if (digits.length === 3) digits = digits.replace(/./g, "$&$&");
  const value = parseInt(digits, 16);
  return [((value >> 16) & 255) / 255, ((value >> 8) & 255) / 255, (value & 255) / 255];
}

export function rgbToHex(rgb: RGB): string {
  const byte = (v: number): string =>
    Math.round(Math.min(1, Math.max(0, v)) * 255)
      .toString(16)
      .padStart(2, "0");
  return `#${byte(rgb[0])}${byte(rgb[1])}${byte(rgb[2])}`;
}

/** The color at t (clamped to 0..1) between from and to. */
export function gradient(t: number, from: RGB, to: RGB): RGB {
  const u = Math.min(1, Math.max(0, t));
  return [
    from[0] + (to[0] - from[0]) * u,
    from[1] + (to[1] - from[1]) * u,
    from[2] + (to[2] - from[2]) * u,
  ];
}
