/** The C-space plot (as the Motion Strategy Library offered): the roadmap projected onto two
 * DOFs in a 2D canvas, colored like the 3D view and linked to it by selection.
 *
 * Speed at 1M edges: the projection is computed once per roadmap or axes change; nodes and
 * edges are grouped by color once per color change, so that each color is one Path2D stroked
 * or filled once; the paths are built in one pass over the arrays (skipping hidden components)
 * only when the zoom, the colors or the visibility change; panning re-strokes them translated,
 * and a wheel zoom of a large roadmap scaled until the wheel rests. They are drawn into an
 * offscreen layer, over which hover, selection, the highlighted path and the axes are drawn;
 * all drawing is coalesced into one animation frame. Timed only in node with a stand-in Path2D
 * (100k nodes, 1M edges: grouping and building ~150 ms, a pan or lazy zoom frame <1 ms, a
 * hover pick <1 ms); the browser's cost of building and stroking 1M segments is still to time. */
import {
  BACKGROUND_COLOR,
  DEFAULT_COLORING,
  PATH_COLOR,
  SELECTION_COLOR,
  componentPalette,
  nodeColors,
  rgbToHex,
} from "./colors";
import {
  buildGrid,
  fitViewport,
  formatTick,
  nearestInGrid,
  niceTicks,
  panViewport,
  projectNodes,
  projectToScreen,
  projectionBounds,
  screenToData,
  tickStep,
  viewBounds,
  zoomViewport,
  type Bounds,
  type DofBound,
  type GridIndex,
  type Rect,
  type Viewport,
} from "./projection";

export interface CSpaceData {
  /** (N, D) configuration of each node. */
  configs: Float32Array;
  dofs: number;
  /** (E, 2) node rows of each edge. */
  edges: Uint32Array;
  /** (N) component of each node. */
  components: Uint32Array;
  dofNames: string[];
  dofBounds: DofBound[];
}

const MARGIN = { left: 56, right: 12, top: 10, bottom: 40 };
/** Pixels within which a click or hover picks a node. */
const PICK_RADIUS = 8;
const PICK_CELL = 16;
/** Pixels a press may move and still count as a click, not a pan. */
const CLICK_SLOP = 4;
/** Zoom limits relative to the fitted view. */
const MIN_ZOOM = 0.5;
const MAX_ZOOM = 1e5;
/** Above this many edges and nodes, rebuilding the paths each frame of a wheel zoom would
 * stutter: the old paths are drawn scaled until the wheel has rested ZOOM_SETTLE_MS. */
const LAZY_ZOOM_ITEMS = 200_000;
const ZOOM_SETTLE_MS = 150;
const EDGE_ALPHA = 0.45;
const FONT = "11px system-ui, sans-serif";
const BACKGROUND_CSS = rgbToHex(BACKGROUND_COLOR);
const PATH_CSS = rgbToHex(PATH_COLOR);
const SELECTION_CSS = rgbToHex(SELECTION_COLOR);
const AXIS_CSS = "#5c616b";
const GRID_CSS = "rgba(255, 255, 255, 0.06)";
const TEXT_CSS = "#c4c8cf";
const HOVER_CSS = "rgba(255, 255, 255, 0.7)";

/** Nodes and edges grouped by color (4 bits a channel, so at most 4096 groups however many
 * components there are): group g's nodes are nodeOrder[nodeStart[g]] ..
 * nodeOrder[nodeStart[g + 1] - 1], its edges likewise; an edge takes its first node's color. */
interface ColorGroups {
  css: string[];
  nodeStart: Uint32Array;
  nodeOrder: Uint32Array;
  edgeStart: Uint32Array;
  edgeOrder: Uint32Array;
}

/** The rows of keys in ascending key order (stable), with where each key's rows start. */
function countingSort(
  keys: Uint32Array,
  count: number,
): { start: Uint32Array; order: Uint32Array } {
  const start = new Uint32Array(count + 1);
  for (let k = 0; k < keys.length; k++) start[keys[k]! + 1]!++;
  for (let g = 0; g < count; g++) start[g + 1]! += start[g]!;
  const fill = start.slice(0, count);
  const order = new Uint32Array(keys.length);
  for (let k = 0; k < keys.length; k++) order[fill[keys[k]!]!++] = k;
  return { start, order };
}

function groupByColor(colors: Float32Array, edges: Uint32Array, n: number): ColorGroups {
  const nibble = (v: number): number => Math.min(15, Math.max(0, Math.round(v * 15))) | 0;
  const groupOf = new Uint32Array(n);
  const groups = new Map<number, number>();
  const css: string[] = [];
  for (let k = 0; k < n; k++) {
    const r = colors[3 * k]!;
    const g = colors[3 * k + 1]!;
    const b = colors[3 * k + 2]!;
    const key = (nibble(r) << 8) | (nibble(g) << 4) | nibble(b);
    let group = groups.get(key);
    if (group === undefined) {
      group = css.length;
      groups.set(key, group);
      css.push(rgbToHex([r, g, b]));
    }
    groupOf[k] = group;
  }
  const edgeGroup = new Uint32Array(edges.length >> 1);
  for (let e = 0; e < edgeGroup.length; e++) edgeGroup[e] = groupOf[edges[2 * e]!]!;
  const nodes = countingSort(groupOf, css.length);
  const byEdge = countingSort(edgeGroup, css.length);
  return {
    css,
    nodeStart: nodes.start,
    nodeOrder: nodes.order,
    edgeStart: byEdge.start,
    edgeOrder: byEdge.order,
  };
}

/** Node squares shrink as the roadmap grows, to keep dense ones legible. */
function nodeSize(n: number): number {
  return n > 20000 ? 2 : n > 2000 ? 3 : 4;
}

interface Paths {
  /** Per color group; null where the group draws nothing. */
  edges: (Path2D | null)[];
  nodes: (Path2D | null)[];
  /** The viewport the paths were built in. */
  view: Viewport;
}

export class CSpacePlot {
  /** Called with the node a click picked (-1: a click off the nodes cleared the selection). */
  onSelect: ((node: number) => void) | null = null;
  private readonly ctx: CanvasRenderingContext2D;
  private readonly layer: HTMLCanvasElement;
  private readonly layerCtx: CanvasRenderingContext2D;
  private data: CSpaceData | null = null;
  private axisX = 0;
  private axisY = 1;
  /** (N, 2) the nodes in data coordinates of the current axes. */
  private points: Float32Array = new Float32Array(0);
  private bounds: Bounds = { minX: -1, maxX: 1, minY: -1, maxY: 1 };
  private home: Viewport;
  private view: Viewport;
  private width = 0;
  private height = 0;
  private dpr = 1;
  private colors: Float32Array | null = null;
  private groups: ColorGroups | null = null;
  private visible: Uint8Array | null = null;
  private highlight: Uint32Array | null = null;
  private selected = -1;
  private hovered = -1;
  private paths: Paths | null = null;
  private drawnEdges = 0;
  /** Per node, 1 where it can be picked (shown or highlighted); null: all can. */
  private pickable: Uint8Array | null = null;
  /** (N, 2) pixel positions of the nodes, for picking. */
  private screen: Float32Array = new Float32Array(0);
  /** The grid over `screen`; null after the view or the pickable nodes change. */
  private pick: GridIndex | null = null;
  private layerDirty = true;
  private frame = 0;
  /** Timer pending while a large roadmap is being zoomed: its paths are rebuilt when it fires,
   * and drawn scaled till then. */
  private zoomSettle = 0;
  private drag: { id: number; x: number; y: number; moved: boolean } | null = null;

  constructor(private readonly canvas: HTMLCanvasElement) {
    const ctx = canvas.getContext("2d");
    this.layer = canvas.ownerDocument.createElement("canvas");
    const layerCtx = this.layer.getContext("2d", { alpha: false });
    if (ctx === null || layerCtx === null) throw new Error("no 2D canvas context");
    this.ctx = ctx;
    this.layerCtx = layerCtx;
    this.home = fitViewport(this.bounds, this.area());
    this.view = this.home;
    canvas.addEventListener("wheel", this.onWheel, { passive: false });
    canvas.addEventListener("pointerdown", this.onPointerDown);
    canvas.addEventListener("pointermove", this.onPointerMove);
    canvas.addEventListener("pointerup", this.onPointerUp);
    canvas.addEventListener("pointercancel", this.onPointerCancel);
    canvas.addEventListener("pointerleave", this.onPointerLeave);
    canvas.addEventListener("dblclick", this.onDoubleClick);
    this.resize();
  }

  /** The roadmap's sizes, and the edges the last drawing of its paths drew. */
  get stats(): { nodes: number; edges: number; drawnEdges: number } {
    return {
      nodes: this.nodeCount(),
      edges: this.data === null ? 0 : this.data.edges.length >> 1,
      drawnEdges: this.drawnEdges,
    };
  }

  /** Where a node is on the canvas now (CSS pixels), or null when there is no such node. */
  screenOf(node: number): [number, number] | null {
    if (node < 0 || 2 * node + 1 >= this.points.length) return null;
    const [x = 0, y = 0] = projectToScreen(this.points.subarray(2 * node, 2 * node + 2), this.view);
    return [x, y];
  }

  /** Keeps the axes when the new roadmap has them, else plots DOFs 0 and 1. Clears what
   * belongs to the previous roadmap (node colors, visibility, highlight, selection): set them
   * after this. */
  setRoadmap(data: CSpaceData | null): void {
    this.data = data !== null && data.dofs > 0 ? data : null;
    if (this.data !== null && Math.max(this.axisX, this.axisY) >= this.data.dofs) {
      this.axisX = 0;
      this.axisY = Math.min(1, this.data.dofs - 1);
    }
    this.colors = null;
    this.groups = null;
    this.visible = null;
    this.highlight = null;
    this.selected = -1;
    this.hovered = -1;
    this.updatePickable();
    this.project();
  }

  /** Plots DOF i across and DOF j up (both below the roadmap's DOF count). */
  setAxes(i: number, j: number): void {
    const dofs = this.data === null ? Infinity : this.data.dofs;
    if (!(Number.isInteger(i) && Number.isInteger(j) && i >= 0 && j >= 0 && i < dofs && j < dofs)) {
      throw new RangeError(`axes (${i}, ${j}) out of ${dofs} DOFs`);
    }
    if (i === this.axisX && j === this.axisY) return;
    this.axisX = i;
    this.axisY = j;
    this.project();
  }

  /** (N, 3) sRGB colors from colors.ts; without them (or with a length other than the
   * roadmap's) the plot uses the default coloring. */
  setNodeColors(colors: Float32Array): void {
    this.colors = colors;
    this.groups = null;
    this.paths = null;
    this.invalidate(true);
  }

  /** Per component, 1 = shown; null shows all. */
  setVisibleComponents(visible: Uint8Array | null): void {
    this.visible = visible;
    this.paths = null;
    this.updatePickable();
    this.invalidate(true);
  }

  /** The nodes a path used, in path order: drawn emphasized and joined, even if hidden. */
  setHighlight(nodes: Uint32Array | null): void {
    this.highlight = nodes;
    this.updatePickable();
    this.invalidate(false);
  }

  /** The node drawn ringed as selected, -1 for none. */
  setSelection(node: number): void {
    if (node === this.selected) return;
    this.selected = node;
    this.invalidate(false);
  }

  /** Fits the canvas to its CSS box at the device pixel ratio, keeping the zoom and the data
   * point at the plot's center. */
  resize(): void {
    const before = this.area();
    const zoom = this.view.scaleX / this.home.scaleX;
    const [cx, cy] = screenToData(
      this.view,
      before.left + before.width / 2,
      before.top + before.height / 2,
    );
    const box = this.canvas.getBoundingClientRect();
    this.dpr = window.devicePixelRatio || 1;
    this.width = box.width;
    this.height = box.height;
    for (const canvas of [this.canvas, this.layer]) {
      canvas.width = Math.max(1, Math.round(box.width * this.dpr));
      canvas.height = Math.max(1, Math.round(box.height * this.dpr));
    }
    const area = this.area();
    this.home = fitViewport(this.bounds, area);
    const scaleX = this.home.scaleX * zoom;
    const scaleY = this.home.scaleY * zoom;
    this.view = {
      scaleX,
      scaleY,
      offsetX: area.left + area.width / 2 - scaleX * cx,
      offsetY: area.top + area.height / 2 + scaleY * cy,
    };
    this.viewChanged();
  }

  dispose(): void {
    if (this.frame !== 0) cancelAnimationFrame(this.frame);
    this.frame = 0;
    clearTimeout(this.zoomSettle);
    this.zoomSettle = 0;
    const canvas = this.canvas;
    canvas.removeEventListener("wheel", this.onWheel);
    canvas.removeEventListener("pointerdown", this.onPointerDown);
    canvas.removeEventListener("pointermove", this.onPointerMove);
    canvas.removeEventListener("pointerup", this.onPointerUp);
    canvas.removeEventListener("pointercancel", this.onPointerCancel);
    canvas.removeEventListener("pointerleave", this.onPointerLeave);
    canvas.removeEventListener("dblclick", this.onDoubleClick);
    this.onSelect = null;
    this.data = null;
    this.groups = null;
    this.paths = null;
    this.pick = null;
    this.layer.width = this.layer.height = 0;
  }

  private nodeCount(): number {
    return this.data === null ? 0 : this.data.components.length;
  }

  private area(): Rect {
    return {
      left: MARGIN.left,
      top: MARGIN.top,
      width: Math.max(1, this.width - MARGIN.left - MARGIN.right),
      height: Math.max(1, this.height - MARGIN.top - MARGIN.bottom),
    };
  }

  /** Projects the nodes on the current axes and fits the view to them. */
  private project(): void {
    const data = this.data;
    if (data === null) {
      this.points = new Float32Array(0);
      this.bounds = { minX: -1, maxX: 1, minY: -1, maxY: 1 };
    } else {
      const reuse = this.points.length === 2 * this.nodeCount() ? this.points : undefined;
      this.points = projectNodes(data.configs, data.dofs, this.axisX, this.axisY, reuse);
      this.bounds = projectionBounds(this.points, [
        data.dofBounds[this.axisX],
        data.dofBounds[this.axisY],
      ]);
    }
    this.home = fitViewport(this.bounds, this.area());
    this.view = this.home;
    this.paths = null;
    this.viewChanged();
  }

  private updatePickable(): void {
    const data = this.data;
    this.pick = null;
    if (data === null || this.visible === null) {
      this.pickable = null;
      return;
    }
    const { components } = data;
    const visible = this.visible;
    const pickable = new Uint8Array(components.length);
    for (let k = 0; k < components.length; k++) pickable[k] = visible[components[k]!] ? 1 : 0;
    const highlight = this.highlight;
    if (highlight !== null) for (let k = 0; k < highlight.length; k++) pickable[highlight[k]!] = 1;
    this.pickable = pickable;
  }

  private viewChanged(): void {
    this.pick = null;
    this.invalidate(true);
  }

  private invalidate(layer: boolean): void {
    if (layer) this.layerDirty = true;
    if (this.frame === 0) this.frame = requestAnimationFrame(this.draw);
  }

  private ensureGroups(data: CSpaceData): ColorGroups {
    if (this.groups !== null) return this.groups;
    const n = this.nodeCount();
    let colors = this.colors;
    if (colors === null || colors.length !== 3 * n) {
      let count = 0;
      for (let k = 0; k < n; k++) count = Math.max(count, data.components[k]! + 1);
      colors = nodeColors(data.components, componentPalette(count, DEFAULT_COLORING, new Map()));
    }
    this.groups = groupByColor(colors, data.edges, n);
    return this.groups;
  }

  /** One pass over the edges and one over the nodes, in color-group order. */
  private buildPaths(data: CSpaceData, groups: ColorGroups): Paths {
    const { scaleX, scaleY, offsetX, offsetY } = this.view;
    const { edges, components } = data;
    const { points, visible } = this;
    const size = nodeSize(this.nodeCount());
    const half = size / 2;
    const edgePaths: (Path2D | null)[] = [];
    const nodePaths: (Path2D | null)[] = [];
    let drawn = 0;
    for (let g = 0; g < groups.css.length; g++) {
      let path = new Path2D();
      let count = 0;
      for (let s = groups.edgeStart[g]!; s < groups.edgeStart[g + 1]!; s++) {
        const e = groups.edgeOrder[s]!;
        const a = edges[2 * e]!;
        if (visible !== null && !visible[components[a]!]) continue;
        const b = edges[2 * e + 1]!;
        path.moveTo(offsetX + scaleX * points[2 * a]!, offsetY - scaleY * points[2 * a + 1]!);
        path.lineTo(offsetX + scaleX * points[2 * b]!, offsetY - scaleY * points[2 * b + 1]!);
        count++;
      }
      edgePaths.push(count > 0 ? path : null);
      drawn += count;
      path = new Path2D();
      count = 0;
      for (let s = groups.nodeStart[g]!; s < groups.nodeStart[g + 1]!; s++) {
        const k = groups.nodeOrder[s]!;
        if (visible !== null && !visible[components[k]!]) continue;
        const x = offsetX + scaleX * points[2 * k]!;
        const y = offsetY - scaleY * points[2 * k + 1]!;
        path.rect(x - half, y - half, size, size);
        count++;
      }
      nodePaths.push(count > 0 ? path : null);
    }
    this.drawnEdges = drawn;
    return { edges: edgePaths, nodes: nodePaths, view: this.view };
  }

  private readonly draw = (): void => {
    this.frame = 0;
    if (this.width <= 0 || this.height <= 0) return;
    const area = this.area();
    const shown = viewBounds(this.view, area);
    const xCount = area.width / 80;
    const yCount = area.height / 40;
    const xTicks = niceTicks(shown.minX, shown.maxX, xCount);
    const yTicks = niceTicks(shown.minY, shown.maxY, yCount);
    if (this.layerDirty) {
      this.drawLayer(area, xTicks, yTicks);
      this.layerDirty = false;
    }
    const ctx = this.ctx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(this.layer, 0, 0);
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    if (this.data === null) {
      ctx.fillStyle = TEXT_CSS;
      ctx.font = FONT;
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      ctx.fillText("No roadmap", this.width / 2, this.height / 2);
      return;
    }
    this.drawOverlay(area);
    const xStep = tickStep(shown.minX, shown.maxX, xCount);
    const yStep = tickStep(shown.minY, shown.maxY, yCount);
    this.drawAxes(this.data, area, xTicks, xStep, yTicks, yStep);
  };

  /** Background, grid lines, edges and nodes. */
  private drawLayer(area: Rect, xTicks: number[], yTicks: number[]): void {
    const c = this.layerCtx;
    c.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    c.fillStyle = BACKGROUND_CSS;
    c.fillRect(0, 0, this.width, this.height);
    const data = this.data;
    if (data === null) return;
    c.save();
    c.beginPath();
    c.rect(area.left, area.top, area.width, area.height);
    c.clip();
    const { scaleX, scaleY, offsetX, offsetY } = this.view;
    c.beginPath();
    for (const t of xTicks) {
      const x = Math.round(offsetX + scaleX * t) + 0.5;
      c.moveTo(x, area.top);
      c.lineTo(x, area.top + area.height);
    }
    for (const t of yTicks) {
      const y = Math.round(offsetY - scaleY * t) + 0.5;
      c.moveTo(area.left, y);
      c.lineTo(area.left + area.width, y);
    }
    c.strokeStyle = GRID_CSS;
    c.lineWidth = 1;
    c.stroke();
    const groups = this.ensureGroups(data);
    const built = this.paths;
    const rescaled =
      built !== null && (built.view.scaleX !== scaleX || built.view.scaleY !== scaleY);
    const paths =
      built === null || (rescaled && this.zoomSettle === 0) ? this.buildPaths(data, groups) : built;
    this.paths = paths;
    // The paths' pixels to the current view's: a translation after a pan, a scale too while a
    // large roadmap is being zoomed.
    const kx = scaleX / paths.view.scaleX;
    const ky = scaleY / paths.view.scaleY;
    c.setTransform(
      this.dpr * kx,
      0,
      0,
      this.dpr * ky,
      this.dpr * (offsetX - kx * paths.view.offsetX),
      this.dpr * (offsetY - ky * paths.view.offsetY),
    );
    c.lineWidth = 1 / Math.sqrt(kx * ky);
    c.globalAlpha = EDGE_ALPHA;
    for (let g = 0; g < groups.css.length; g++) {
      const path = paths.edges[g];
      if (!path) continue;
      c.strokeStyle = groups.css[g]!;
      c.stroke(path);
    }
    c.globalAlpha = 1;
    for (let g = 0; g < groups.css.length; g++) {
      const path = paths.nodes[g];
      if (!path) continue;
      c.fillStyle = groups.css[g]!;
      c.fill(path);
    }
    c.restore();
  }

  /** The highlighted path, the hovered node and the selection. */
  private drawOverlay(area: Rect): void {
    const ctx = this.ctx;
    const { scaleX, scaleY, offsetX, offsetY } = this.view;
    const points = this.points;
    const n = this.nodeCount();
    ctx.save();
    ctx.beginPath();
    ctx.rect(area.left, area.top, area.width, area.height);
    ctx.clip();
    const highlight = this.highlight;
    if (highlight !== null && highlight.length > 0) {
      ctx.beginPath();
      let first = true;
      for (let k = 0; k < highlight.length; k++) {
        const node = highlight[k]!;
        if (node >= n) continue;
        const x = offsetX + scaleX * points[2 * node]!;
        const y = offsetY - scaleY * points[2 * node + 1]!;
        if (first) ctx.moveTo(x, y);
        else ctx.lineTo(x, y);
        first = false;
      }
      ctx.strokeStyle = PATH_CSS;
      ctx.lineWidth = 2;
      ctx.stroke();
      const half = nodeSize(n) / 2 + 1.5;
      ctx.fillStyle = PATH_CSS;
      for (let k = 0; k < highlight.length; k++) {
        const node = highlight[k]!;
        if (node >= n) continue;
        const x = offsetX + scaleX * points[2 * node]!;
        const y = offsetY - scaleY * points[2 * node + 1]!;
        ctx.fillRect(x - half, y - half, 2 * half, 2 * half);
      }
    }
    const ring = (node: number, radius: number, color: string, width: number): void => {
      if (node < 0 || node >= n) return;
      ctx.beginPath();
      ctx.arc(
        offsetX + scaleX * points[2 * node]!,
        offsetY - scaleY * points[2 * node + 1]!,
        radius,
        0,
        2 * Math.PI,
      );
      ctx.strokeStyle = color;
      ctx.lineWidth = width;
      ctx.stroke();
    };
    ring(this.hovered, 6, HOVER_CSS, 1.5);
    ring(this.selected, 7, BACKGROUND_CSS, 4);
    ring(this.selected, 7, SELECTION_CSS, 2);
    ctx.restore();
  }

  /** Frame, ticks with labels, the DOF names, and the hovered node's coordinates. */
  private drawAxes(
    data: CSpaceData,
    area: Rect,
    xTicks: number[],
    xStep: number,
    yTicks: number[],
    yStep: number,
  ): void {
    const ctx = this.ctx;
    const { scaleX, scaleY, offsetX, offsetY } = this.view;
    const bottom = area.top + area.height;
    ctx.strokeStyle = AXIS_CSS;
    ctx.lineWidth = 1;
    ctx.strokeRect(area.left + 0.5, area.top + 0.5, area.width - 1, area.height - 1);
    ctx.beginPath();
    for (const t of xTicks) {
      const x = Math.round(offsetX + scaleX * t) + 0.5;
      ctx.moveTo(x, bottom);
      ctx.lineTo(x, bottom + 4);
    }
    for (const t of yTicks) {
      const y = Math.round(offsetY - scaleY * t) + 0.5;
      ctx.moveTo(area.left - 4, y);
      ctx.lineTo(area.left, y);
    }
    ctx.stroke();
    ctx.fillStyle = TEXT_CSS;
    ctx.font = FONT;
    ctx.textAlign = "center";
    ctx.textBaseline = "top";
    for (const t of xTicks) ctx.fillText(formatTick(t, xStep), offsetX + scaleX * t, bottom + 6);
    ctx.textAlign = "right";
    ctx.textBaseline = "middle";
    for (const t of yTicks) ctx.fillText(formatTick(t, yStep), area.left - 6, offsetY - scaleY * t);
    const name = (axis: number): string => data.dofNames[axis] ?? `DOF ${axis}`;
    ctx.textAlign = "center";
    ctx.textBaseline = "bottom";
    ctx.fillText(name(this.axisX), area.left + area.width / 2, this.height - 4);
    ctx.save();
    ctx.translate(4, area.top + area.height / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textBaseline = "top";
    ctx.fillText(name(this.axisY), 0, 0);
    ctx.restore();
    const hovered = this.hovered;
    if (hovered >= 0 && hovered < this.nodeCount()) {
      const x = this.points[2 * hovered]!;
      const y = this.points[2 * hovered + 1]!;
      ctx.textAlign = "left";
      ctx.textBaseline = "top";
      ctx.fillText(
        `node ${hovered}  (${x.toFixed(3)}, ${y.toFixed(3)})`,
        area.left + 6,
        area.top + 4,
      );
    }
  }

  private local(event: MouseEvent): [number, number] {
    const box = this.canvas.getBoundingClientRect();
    return [event.clientX - box.left, event.clientY - box.top];
  }

  /** The pickable node within PICK_RADIUS pixels of (x, y) inside the plot, or -1. */
  private pickAt(x: number, y: number): number {
    if (this.data === null) return -1;
    if (this.pick === null) {
      const reuse = this.screen.length === this.points.length ? this.screen : undefined;
      this.screen = projectToScreen(this.points, this.view, reuse);
      const area = this.area();
      const bounds = {
        minX: area.left,
        maxX: area.left + area.width,
        minY: area.top,
        maxY: area.top + area.height,
      };
      this.pick = buildGrid(this.screen, bounds, PICK_CELL, this.pickable ?? undefined);
    }
    return nearestInGrid(this.pick, this.screen, x, y, PICK_RADIUS);
  }

  private setHover(node: number): void {
    if (node === this.hovered) return;
    this.hovered = node;
    this.canvas.style.cursor = node >= 0 ? "pointer" : "";
    this.invalidate(false);
  }

  private readonly onWheel = (event: WheelEvent): void => {
    if (this.data === null) return;
    event.preventDefault();
    const [x, y] = this.local(event);
    const lines = event.deltaMode === 1 ? 16 : event.deltaMode === 2 ? this.height : 1;
    const zoom = this.view.scaleX / this.home.scaleX;
    const target = Math.min(
      MAX_ZOOM,
      Math.max(MIN_ZOOM, zoom * Math.exp(-0.002 * lines * event.deltaY)),
    );
    if (target === zoom) return;
    this.view = zoomViewport(this.view, target / zoom, x, y);
    if (this.data.edges.length / 2 + this.nodeCount() > LAZY_ZOOM_ITEMS) {
      clearTimeout(this.zoomSettle);
      this.zoomSettle = window.setTimeout(() => {
        this.zoomSettle = 0;
        this.invalidate(true);
      }, ZOOM_SETTLE_MS);
    }
    this.viewChanged();
  };

  private readonly onPointerDown = (event: PointerEvent): void => {
    if (event.button !== 0 || this.data === null) return;
    const [x, y] = this.local(event);
    this.drag = { id: event.pointerId, x, y, moved: false };
    this.canvas.setPointerCapture(event.pointerId);
  };

  private readonly onPointerMove = (event: PointerEvent): void => {
    const [x, y] = this.local(event);
    const drag = this.drag;
    if (drag === null || drag.id !== event.pointerId) {
      this.setHover(this.pickAt(x, y));
      return;
    }
    if (!drag.moved && Math.hypot(x - drag.x, y - drag.y) < CLICK_SLOP) return;
    if (!drag.moved) {
      drag.moved = true;
      this.canvas.style.cursor = "grabbing";
      this.setHover(-1);
    }
    this.view = panViewport(this.view, x - drag.x, y - drag.y);
    drag.x = x;
    drag.y = y;
    this.viewChanged();
  };

  private readonly onPointerUp = (event: PointerEvent): void => {
    const drag = this.drag;
    if (drag === null || drag.id !== event.pointerId) return;
    this.drag = null;
    if (drag.moved) {
      this.canvas.style.cursor = "";
      return;
    }
    const node = this.pickAt(...this.local(event));
    if (node === this.selected) return;
    this.setSelection(node);
    this.onSelect?.(node);
  };

  private readonly onPointerCancel = (): void => {
    this.drag = null;
    this.canvas.style.cursor = "";
  };

  private readonly onPointerLeave = (): void => {
    if (this.drag === null) this.setHover(-1);
  };

  private readonly onDoubleClick = (): void => {
    this.view = this.home;
    this.viewChanged();
  };
}
