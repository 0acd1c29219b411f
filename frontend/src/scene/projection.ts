/** Projection of roadmap configurations onto two DOFs, the data-to-pixel viewport of the
 * C-space plot, its axis ticks, and nearest-node picking. Points are (N, 2) Float32Arrays. */

export interface DofBound {
  lower: number | null;
  upper: number | null;
}

export interface Bounds {
  minX: number;
  maxX: number;
  minY: number;
  maxY: number;
}

/** (N, 2): DOF i and DOF j of each (N, D) configuration. */
export function projectNodes(
  configs: Float32Array,
  dofs: number,
  i: number,
  j: number,
  out?: Float32Array,
): Float32Array {
  if (!(Number.isInteger(dofs) && dofs > 0)) throw new RangeError(`bad DOF count ${dofs}`);
  if (!(i >= 0 && i < dofs && j >= 0 && j < dofs && Number.isInteger(i) && Number.isInteger(j))) {
    throw new RangeError(`axes (${i}, ${j}) out of ${dofs} DOFs`);
  }
  const n = Math.floor(configs.length / dofs);
  const result = out ?? new Float32Array(2 * n);
  if (result.length < 2 * n) throw new RangeError(`projectNodes needs ${2 * n} floats`);
  for (let k = 0, c = 0; k < n; k++, c += dofs) {
    result[2 * k] = configs[c + i]!;
    result[2 * k + 1] = configs[c + j]!;
  }
  return result;
}

/** The plotted range of each axis: the DOF's bounds when both are finite, else the data's range
 * (finite values only) padded by 5%; a single value or no data still gets a nonzero range. */
export function projectionBounds(
  points: Float32Array,
  axisBounds?: readonly [DofBound | undefined, DofBound | undefined],
): Bounds {
  const [minX, maxX] = axisRange(points, 0, axisBounds?.[0]);
  const [minY, maxY] = axisRange(points, 1, axisBounds?.[1]);
  return { minX, maxX, minY, maxY };
}

function axisRange(points: Float32Array, axis: number, bound?: DofBound): [number, number] {
  const lower = bound?.lower ?? NaN;
  const upper = bound?.upper ?? NaN;
  if (Number.isFinite(lower) && Number.isFinite(upper) && upper > lower) return [lower, upper];
  let min = Infinity;
  let max = -Infinity;
  for (let k = axis; k < points.length; k += 2) {
    const v = points[k]!;
    if (v < min && v > -Infinity) min = v;
    if (v > max && v < Infinity) max = v;
  }
  if (min > max) return [-1, 1];
  const pad = max > min ? 0.05 * (max - min) : Math.max(0.05 * Math.abs(min), 0.5);
  return [min - pad, max + pad];
}

/** Affine map from data to canvas CSS pixels, y up: px = offsetX + scaleX * x,
 * py = offsetY - scaleY * y. */
export interface Viewport {
  scaleX: number;
  scaleY: number;
  offsetX: number;
  offsetY: number;
}

/** A rectangle in CSS pixels. */
export interface Rect {
  left: number;
  top: number;
  width: number;
  height: number;
}

/** The viewport that fills the area with the bounds (each axis scaled on its own). */
export function fitViewport(bounds: Bounds, area: Rect): Viewport {
  const scaleX = area.width / (bounds.maxX - bounds.minX);
  const scaleY = area.height / (bounds.maxY - bounds.minY);
  return {
    scaleX,
    scaleY,
    offsetX: area.left - scaleX * bounds.minX,
    offsetY: area.top + area.height + scaleY * bounds.minY,
  };
}

/** Zooms by factor keeping the data point under pixel (px, py) in place. */
export function zoomViewport(v: Viewport, factor: number, px: number, py: number): Viewport {
  return {
    scaleX: v.scaleX * factor,
    scaleY: v.scaleY * factor,
    offsetX: px - (px - v.offsetX) * factor,
    offsetY: py - (py - v.offsetY) * factor,
  };
}

export function panViewport(v: Viewport, dx: number, dy: number): Viewport {
  return { ...v, offsetX: v.offsetX + dx, offsetY: v.offsetY + dy };
}

export function screenToData(v: Viewport, px: number, py: number): [number, number] {
  return [(px - v.offsetX) / v.scaleX, (v.offsetY - py) / v.scaleY];
}

/** The data range shown in the area. */
export function viewBounds(v: Viewport, area: Rect): Bounds {
  const [minX, maxY] = screenToData(v, area.left, area.top);
  const [maxX, minY] = screenToData(v, area.left + area.width, area.top + area.height);
  return { minX, maxX, minY, maxY };
}

/** (N, 2) pixel positions of (N, 2) data points. */
export function projectToScreen(
  points: Float32Array,
  v: Viewport,
  out?: Float32Array,
): Float32Array {
  const result = out ?? new Float32Array(points.length);
  if (result.length < points.length)
    throw new RangeError(`projectToScreen needs ${points.length} floats`);
  const { scaleX, scaleY, offsetX, offsetY } = v;
  for (let k = 0; k < points.length; k += 2) {
    result[k] = offsetX + scaleX * points[k]!;
    result[k + 1] = offsetY - scaleY * points[k + 1]!;
  }
  return result;
}

/** Round tick values (steps of 1, 2 or 5 times a power of ten) in [min, max], at most about
 * maxCount of them, without float noise (0.6, not 0.6000000000000001). */
export function niceTicks(min: number, max: number, maxCount: number): number[] {
  if (!(max > min) || !Number.isFinite(max - min)) return Number.isFinite(min) ? [min] : [];
  const step = tickStep(min, max, maxCount);
  const ticks: number[] = [];
  for (let k = Math.ceil(min / step); k * step <= max + step * 1e-9 && ticks.length < 1000; k++) {
    ticks.push(Number((k * step).toPrecision(12)));
  }
  return ticks;
}

export function tickStep(min: number, max: number, maxCount: number): number {
  const raw = (max - min) / Math.max(1, maxCount);
  const magnitude = 10 ** Math.floor(Math.log10(raw));
  const norm = raw / magnitude;
  return (norm <= 1 ? 1 : norm <= 2 ? 2 : norm <= 5 ? 5 : 10) * magnitude;
}

/** A tick label with as many decimals as the step needs, and no "-0". */
export function formatTick(value: number, step: number): string {
  const decimals = Math.min(8, Math.max(0, -Math.floor(Math.log10(step) + 1e-9)));
  const text = value.toFixed(decimals);
  return Number(text) === 0 ? (0).toFixed(decimals) : text;
}

/** The point nearest (x, y) within maxDistance, lowest index on ties; -1 if none. include, per
 * point, limits the candidates to those marked 1. */
export function nearestNode(
  points: Float32Array,
  x: number,
  y: number,
  maxDistance: number,
  include?: Uint8Array,
): number {
  let best = maxDistance * maxDistance;
  let node = -1;
  for (let k = 0, p = 0; p < points.length; k++, p += 2) {
    if (include !== undefined && !include[k]) continue;
    const dx = points[p]! - x;
    const dy = points[p + 1]! - y;
    const d = dx * dx + dy * dy;
    if (d < best || (d === best && node < 0)) {
      best = d;
      node = k;
    }
  }
  return node;
}

/** Points bucketed by square cells over bounds (points outside, or not included, are left out):
 * the points of cell c are nodes[start[c]] .. nodes[start[c + 1] - 1], ascending. */
export interface GridIndex {
  minX: number;
  minY: number;
  cellSize: number;
  cols: number;
  rows: number;
  start: Uint32Array;
  nodes: Uint32Array;
}

const MAX_CELLS = 1 << 20;

/** Builds a grid in two passes (count, then place), O(N + cells). */
export function buildGrid(
  points: Float32Array,
  bounds: Bounds,
  cellSize: number,
  include?: Uint8Array,
): GridIndex {
  if (!(cellSize > 0)) throw new RangeError(`bad cell size ${cellSize}`);
  const width = Math.max(0, bounds.maxX - bounds.minX);
  const height = Math.max(0, bounds.maxY - bounds.minY);
  const size = Math.max(cellSize, Math.sqrt((width * height) / MAX_CELLS));
  const cols = Math.max(1, Math.ceil(width / size));
  const rows = Math.max(1, Math.ceil(height / size));
  const n = points.length >> 1;
  const cellOf = new Int32Array(n);
  const start = new Uint32Array(cols * rows + 1);
  for (let k = 0; k < n; k++) {
    const x = points[2 * k]!;
    const y = points[2 * k + 1]!;
    const inside =
      (include === undefined || include[k] === 1) &&
      x >= bounds.minX &&
      x <= bounds.maxX &&
      y >= bounds.minY &&
      y <= bounds.maxY;
    if (!inside) {
      cellOf[k] = -1;
      continue;
    }
    const col = Math.min(cols - 1, Math.floor((x - bounds.minX) / size));
    const row = Math.min(rows - 1, Math.floor((y - bounds.minY) / size));
    const cell = row * cols + col;
    cellOf[k] = cell;
    start[cell + 1]!++;
  }
  for (let c = 0; c < cols * rows; c++) start[c + 1]! += start[c]!;
  const nodes = new Uint32Array(start[cols * rows]!);
  const fill = start.slice(0, cols * rows);
  for (let k = 0; k < n; k++) {
    const cell = cellOf[k]!;
    if (cell >= 0) nodes[fill[cell]!++] = k;
  }
  return { minX: bounds.minX, minY: bounds.minY, cellSize: size, cols, rows, start, nodes };
}

/** As nearestNode, over the grid's points only, scanning just the cells within maxDistance. */
export function nearestInGrid(
  grid: GridIndex,
  points: Float32Array,
  x: number,
  y: number,
  maxDistance: number,
): number {
  const { minX, minY, cellSize, cols, rows, start, nodes } = grid;
  const c0 = Math.max(0, Math.floor((x - maxDistance - minX) / cellSize));
  const c1 = Math.min(cols - 1, Math.floor((x + maxDistance - minX) / cellSize));
  const r0 = Math.max(0, Math.floor((y - maxDistance - minY) / cellSize));
  const r1 = Math.min(rows - 1, Math.floor((y + maxDistance - minY) / cellSize));
  let best = maxDistance * maxDistance;
  let node = -1;
  for (let r = r0; r <= r1; r++) {
    for (let c = c0; c <= c1; c++) {
      const cell = r * cols + c;
      for (let s = start[cell]!; s < start[cell + 1]!; s++) {
        const k = nodes[s]!;
        const dx = points[2 * k]! - x;
        const dy = points[2 * k + 1]! - y;
        const d = dx * dx + dy * dy;
        if (d < best || (d === best && (node < 0 || k < node))) {
          best = d;
          node = k;
        }
      }
    }
  }
  return node;
}
