/** Picking roadmap nodes and edges in screen space: every node projected once by the
 * view-projection matrix (one pass over the positions), then the nearest within a radius.
 * Cheaper than three.js raycasting at 100k nodes / 1M edges, and exact for points and lines
 * drawn a few pixels wide. */

export interface ScreenPoints {
  /** (N, 2) pixel coordinates; NaN for nodes behind the camera. */
  xy: Float32Array;
  /** (N) normalized depth, for ties. */
  depth: Float32Array;
}

/** Projects (N, 3) positions by a column-major 4x4 view-projection matrix to pixels. */
export function projectToScreen(
  positions: Float32Array,
  m: ArrayLike<number>,
  width: number,
  height: number,
  out?: ScreenPoints,
): ScreenPoints {
  const n = positions.length / 3;
  const xy = out?.xy.length === 2 * n ? out.xy : new Float32Array(2 * n);
  const depth = out?.depth.length === n ? out.depth : new Float32Array(n);
  const e = Float64Array.from(m);
  for (let i = 0; i < n; i++) {
    const x = positions[3 * i]!;
    const y = positions[3 * i + 1]!;
    const z = positions[3 * i + 2]!;
    const w = e[3]! * x + e[7]! * y + e[11]! * z + e[15]!;
    if (w <= 1e-9) {
      xy[2 * i] = NaN;
      xy[2 * i + 1] = NaN;
      depth[i] = Infinity;
      continue;
    }
    xy[2 * i] = ((e[0]! * x + e[4]! * y + e[8]! * z + e[12]!) / w + 1) * 0.5 * width;
    xy[2 * i + 1] = (1 - (e[1]! * x + e[5]! * y + e[9]! * z + e[13]!) / w) * 0.5 * height;
    depth[i] = (e[2]! * x + e[6]! * y + e[10]! * z + e[14]!) / w;
  }
  return { xy, depth };
}

/** The node nearest to (x, y) within `radius` pixels among `rows` (all when null); -1 if none. */
export function nearestNode(
  screen: ScreenPoints,
  x: number,
  y: number,
  radius: number,
  rows: Uint32Array | null = null,
): number {
  let best = -1;
  let bestDistance = radius * radius;
  let bestDepth = Infinity;
  const n = rows === null ? screen.depth.length : rows.length;
  for (let k = 0; k < n; k++) {
    const i = rows === null ? k : rows[k]!;
    const dx = screen.xy[2 * i]! - x;
    const dy = screen.xy[2 * i + 1]! - y;
    const d = dx * dx + dy * dy;
    if (d < bestDistance || (d === bestDistance && screen.depth[i]! < bestDepth)) {
      best = i;
      bestDistance = d;
      bestDepth = screen.depth[i]!;
    }
  }
  return best;
}

/** The nodes (among `rows`, all when null) inside a screen rectangle, by row. */
export function nodesInRect(
  screen: ScreenPoints,
  rect: { x: number; y: number; width: number; height: number },
  rows: Uint32Array | null = null,
): number[] {
  const x0 = Math.min(rect.x, rect.x + rect.width);
  const x1 = Math.max(rect.x, rect.x + rect.width);
  const y0 = Math.min(rect.y, rect.y + rect.height);
  const y1 = Math.max(rect.y, rect.y + rect.height);
  const out: number[] = [];
  const n = rows === null ? screen.depth.length : rows.length;
  for (let k = 0; k < n; k++) {
    const i = rows === null ? k : rows[k]!;
    const x = screen.xy[2 * i]!;
    const y = screen.xy[2 * i + 1]!;
    if (x >= x0 && x <= x1 && y >= y0 && y <= y1) out.push(i);
  }
  return out;
}

/** The edge (index into the (E, 2) pairs) nearest to (x, y) within `radius` pixels; -1 if none.
 * `shown` (per edge) skips hidden edges when given. */
export function nearestEdge(
  screen: ScreenPoints,
  edges: Uint32Array,
  x: number,
  y: number,
  radius: number,
  shown: ((edge: number) => boolean) | null = null,
): number {
  let best = -1;
  let bestDistance = radius * radius;
  const xy = screen.xy;
  const count = edges.length / 2;
  for (let e = 0; e < count; e++) {
    const u = edges[2 * e]!;
    const v = edges[2 * e + 1]!;
    const ax = xy[2 * u]!;
    const ay = xy[2 * u + 1]!;
    const bx = xy[2 * v]!;
    const by = xy[2 * v + 1]!;
    // Cheap reject by the segment's box (NaN compares false, so edges behind the camera drop out).
    if (!(Math.min(ax, bx) - radius <= x && x <= Math.max(ax, bx) + radius)) continue;
    if (!(Math.min(ay, by) - radius <= y && y <= Math.max(ay, by) + radius)) continue;
    const dx = bx - ax;
    const dy = by - ay;
    const length2 = dx * dx + dy * dy;
    const t = length2 > 0 ? Math.min(Math.max(((x - ax) * dx + (y - ay) * dy) / length2, 0), 1) : 0;
    const px = ax + t * dx - x;
    const py = ay + t * dy - y;
    const d = px * px + py * py;
    if (d < bestDistance && (shown === null || shown(e))) {
      best = e;
      bestDistance = d;
    }
  }
  return best;
}
