/** The roadmap at scale: edges as one LineSegments whose index is the buffer's edge pairs and
 * whose positions are the buffer's node positions (both used in place, no copy); nodes as
 * points or instanced boxes over the same positions; the path's nodes and edges, invalid ones
 * and the selection as small overlays. Hiding components rebuilds only the index arrays. */
import * as THREE from "three";
import type {
  RoadmapBuffer,
  RoadmapIntermediatesBuffer,
  RoadmapValidityBuffer,
} from "../api/buffers";

export type NodeShape = "points" | "boxes" | "robots";

export interface RoadmapStyle {
  nodeShape: NodeShape;
  /** Points: pixels; boxes: multiples of the layer's box unit (a fraction of the scene). */
  nodeSize: number;
  showNodes: boolean;
  showEdges: boolean;
  /** Per component, 1 = shown; null shows all. */
  visibleComponents: Uint8Array | null;
}

export interface OverlayColors {
  path: THREE.ColorRepresentation;
  invalid: THREE.ColorRepresentation;
  selection: THREE.ColorRepresentation;
}

/** While the camera moves, at most about this many edges and nodes are drawn (a strided
 * sample), so that a million-edge roadmap stays interactive on a software GL: its frame
 * costs about a second there, a tenth of it about a tenth. */
export const MOVING_EDGES = 100_000;
export const MOVING_NODES = 20_000;

/** Every k-th item of an index of `width`-wide items, k chosen so at most `limit` remain;
 * null when there are no more than `limit`. */
export function strided(index: Uint32Array, width: number, limit: number): Uint32Array | null {
  const count = index.length / width;
  if (count <= limit) return null;
  const step = Math.ceil(count / limit);
  const kept = Math.ceil(count / step);
  const out = new Uint32Array(kept * width);
  for (let k = 0; k < kept; k++) {
    for (let j = 0; j < width; j++) out[k * width + j] = index[k * step * width + j]!;
  }
  return out;
}

/** Rows of the index (edge pairs or nodes) whose components are shown. */
export function visibleEdgeIndex(
  edges: Uint32Array,
  components: Uint32Array,
  visible: Uint8Array | null,
): Uint32Array {
  if (visible === null) return edges;
  let count = 0;
  for (let e = 0; e < edges.length; e += 2) if (visible[components[edges[e]!]!]) count += 2;
  const out = new Uint32Array(count);
  let k = 0;
  for (let e = 0; e < edges.length; e += 2) {
    const u = edges[e]!;
    if (visible[components[u]!]) {
      out[k++] = u;
      out[k++] = edges[e + 1]!;
    }
  }
  return out;
}

export function visibleNodeIndex(components: Uint32Array, visible: Uint8Array | null): Uint32Array {
  const n = components.length;
  let count = 0;
  for (let i = 0; i < n; i++) if (visible === null || visible[components[i]!]) count++;
  const out = new Uint32Array(count);
  let k = 0;
  for (let i = 0; i < n; i++) if (visible === null || visible[components[i]!]) out[k++] = i;
  return out;
}

/** The node pairs of some edges (rows of the (E, 2) pairs). */
export function pairsOf(edges: Uint32Array, rows: ArrayLike<number>): Uint32Array {
  const out = new Uint32Array(2 * rows.length);
  for (let k = 0; k < rows.length; k++) {
    out[2 * k] = edges[2 * rows[k]!]!;
    out[2 * k + 1] = edges[2 * rows[k]! + 1]!;
  }
  return out;
}

/** Edge pairs flagged 0 in a per-edge validity array. */
export function flaggedEdges(edges: Uint32Array, valid: Uint8Array): Uint32Array {
  const out: number[] = [];
  for (let e = 0; e < valid.length; e++) if (!valid[e]) out.push(edges[2 * e]!, edges[2 * e + 1]!);
  return Uint32Array.from(out);
}

export function flaggedNodes(valid: Uint8Array): Uint32Array {
  const out: number[] = [];
  for (let i = 0; i < valid.length; i++) if (!valid[i]) out.push(i);
  return Uint32Array.from(out);
}

/** The edge pairs without the edges drawn as polylines (all of them when none is). */
export function straightEdges(edges: Uint32Array, curved: Uint32Array | null): Uint32Array {
  if (curved === null || curved.length === 0) return edges;
  const skip = new Uint8Array(edges.length / 2);
  for (const e of curved) skip[e] = 1;
  const out: number[] = [];
  for (let e = 0; e < skip.length; e++) if (!skip[e]) out.push(edges[2 * e]!, edges[2 * e + 1]!);
  return Uint32Array.from(out);
}

/** Colors of [the N nodes, then the K intermediate points]: a point takes the color of the
 * first node of its edge. */
export function polylineColors(
  nodeColors: Float32Array,
  edges: Uint32Array,
  intermediates: RoadmapIntermediatesBuffer,
): Float32Array {
  const n = nodeColors.length / 3;
  const out = new Float32Array(3 * (n + intermediates.pointCount));
  out.set(nodeColors);
  const { segments, edges: owner } = intermediates;
  for (let s = 0; s < owner.length; s++) {
    const from = edges[2 * owner[s]!]!;
    for (const point of [segments[2 * s]!, segments[2 * s + 1]!]) {
      if (point >= n) out.set(nodeColors.subarray(3 * from, 3 * from + 3), 3 * point);
    }
  }
  return out;
}

/** Segment pairs of the polylines whose edges are shown. */
export function visibleSegments(
  intermediates: RoadmapIntermediatesBuffer,
  edges: Uint32Array,
  components: Uint32Array,
  visible: Uint8Array | null,
): Uint32Array {
  const { segments, edges: owner } = intermediates;
  if (visible === null) return segments;
  const out: number[] = [];
  for (let s = 0; s < owner.length; s++) {
    if (visible[components[edges[2 * owner[s]!]!]!])
      out.push(segments[2 * s]!, segments[2 * s + 1]!);
  }
  return Uint32Array.from(out);
}

function indexedGeometry(
  position: THREE.BufferAttribute,
  index: Uint32Array,
  color?: THREE.BufferAttribute,
) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", position);
  if (color !== undefined) geometry.setAttribute("color", color);
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  return geometry;
}

export class RoadmapLayer {
  readonly group = new THREE.Group();
  data: RoadmapBuffer | null = null;
  private position: THREE.BufferAttribute | null = null;
  private color: THREE.BufferAttribute | null = null;
  private edges: THREE.LineSegments | null = null;
  /** Strided samples of the edges and points, drawn instead of them while the camera moves. */
  private anchor: THREE.Points | null = null;
  private movingEdges: THREE.LineSegments | null = null;
  private movingPoints: THREE.Points | null = null;
  private moving = false;
  /** Edges through intermediate configurations, with their own positions and colors. */
  private polylines: THREE.LineSegments | null = null;
  private intermediates: RoadmapIntermediatesBuffer | null = null;
  private points: THREE.Points | null = null;
  private boxes: THREE.InstancedMesh | null = null;
  private overlays = new THREE.Group();
  private selection: THREE.Object3D | null = null;
  private pathNodes: Uint32Array = new Uint32Array(0);
  private pathEdges: Uint32Array = new Uint32Array(0);
  private validity: RoadmapValidityBuffer | null = null;
  private style: RoadmapStyle = {
    nodeShape: "points",
    nodeSize: 4,
    showNodes: true,
    showEdges: true,
    visibleComponents: null,
  };
  private colors: OverlayColors;
  private boxGeometry = new THREE.BoxGeometry(1, 1, 1);
  /** The world size of a box node of size 1. */
  private boxUnit = 1;
  /** Edge and node indices drawn now (the visible components). */
  drawnEdges = 0;
  drawnNodes = 0;
  /** Of the edges drawn, those drawn as polylines through intermediate configurations. */
  drawnCurved = 0;
  /** Rows of the nodes of the shown components; null when all are shown. */
  shownNodes: Uint32Array | null = null;

  constructor(colors: OverlayColors) {
    this.colors = colors;
    this.group.name = "roadmap";
    this.overlays.name = "roadmap overlays";
    this.group.add(this.overlays);
  }

  load(
    data: RoadmapBuffer | null,
    nodeColors: Float32Array | null,
    path: { nodes: readonly number[]; edges: readonly number[] },
    intermediates: RoadmapIntermediatesBuffer | null = null,
    boxUnit = 1,
  ): void {
    this.clear();
    this.data = data;
    this.boxUnit = boxUnit;
    this.intermediates = intermediates;
    if (data === null) return;
    this.position = new THREE.BufferAttribute(data.positions, 3);
    this.color = new THREE.BufferAttribute(
      nodeColors ?? new Float32Array(3 * data.nodeCount).fill(1),
      3,
    );
    this.anchor = this.anchorOf(this.position, this.color);
    this.group.add(this.anchor);
    this.pathNodes = Uint32Array.from(path.nodes);
    this.pathEdges = Uint32Array.from(path.edges);
    this.rebuild();
  }

  setNodeColors(colors: Float32Array): void {
    if (this.color === null) return;
    (this.color.array as Float32Array).set(colors);
    this.color.needsUpdate = true;
    this.paintBoxes();
    if (this.polylines !== null && this.data !== null && this.intermediates !== null) {
      const attribute = this.polylines.geometry.getAttribute("color") as THREE.BufferAttribute;
      (attribute.array as Float32Array).set(
        polylineColors(colors, this.data.edges, this.intermediates),
      );
      attribute.needsUpdate = true;
    }
  }

  /** Rebuilds only when something changed: a rebuild re-uploads the index buffers. */
  setStyle(style: Partial<RoadmapStyle>): void {
    const next = { ...this.style, ...style };
    const keys = Object.keys(next) as (keyof RoadmapStyle)[];
    if (keys.every((key) => next[key] === this.style[key])) return;
    this.style = next;
    this.rebuild();
  }

  setValidity(validity: RoadmapValidityBuffer | null): void {
    this.validity = validity;
    this.rebuildOverlays();
  }

  /** Highlights nodes (rows) or one edge (row; -1 for none). */
  setSelection(nodes: readonly number[], edge: number): void {
    if (this.selection !== null) {
      this.group.remove(this.selection);
      disposeObject(this.selection);
      this.selection = null;
    }
    if (this.data === null || this.position === null) return;
    const color = this.colors.selection;
    if (edge >= 0) {
      const pair = this.data.edges.slice(2 * edge, 2 * edge + 2);
      const lines = new THREE.LineSegments(
        indexedGeometry(this.position, pair),
        new THREE.LineBasicMaterial({ color, depthTest: false }),
      );
      lines.renderOrder = 3;
      this.selection = lines;
    } else if (nodes.length > 0) {
      const point = new THREE.Points(
        indexedGeometry(this.position, Uint32Array.from(nodes)),
        new THREE.PointsMaterial({
          color,
          size: this.style.nodeSize * 3 + 6,
          sizeAttenuation: false,
          depthTest: false,
        }),
      );
      point.renderOrder = 3;
      this.selection = point;
    }
    if (this.selection !== null) this.group.add(this.selection);
  }

  private rebuild(): void {
    this.disposeMain();
    const data = this.data;
    if (data === null || this.position === null || this.color === null) return;
    const visible = this.style.visibleComponents;
    const curved =
      this.intermediates === null ? null : Array.from(new Set(this.intermediates.edges));
    const straight = straightEdges(data.edges, curved === null ? null : Uint32Array.from(curved));
    const edgeIndex = visibleEdgeIndex(straight, data.components, visible);
    const curvedShown = (curved ?? []).filter(
      (e) => visible === null || visible[data.components[data.edges[2 * e]!]!],
    ).length;
    this.drawnEdges = this.style.showEdges ? edgeIndex.length / 2 + curvedShown : 0;
    this.drawnCurved = this.style.showEdges ? curvedShown : 0;
    if (this.style.showEdges && this.intermediates !== null) {
      this.polylines = this.buildPolylines(data, this.intermediates, visible);
      this.group.add(this.polylines);
    }
    if (this.style.showEdges && edgeIndex.length > 0) {
      this.edges = new THREE.LineSegments(
        indexedGeometry(this.position, edgeIndex, this.color),
        new THREE.LineBasicMaterial({ vertexColors: true }),
      );
      this.edges.name = "roadmap edges";
      this.edges.frustumCulled = false;
      this.group.add(this.edges);
      const sample = strided(edgeIndex, 2, MOVING_EDGES);
      if (sample !== null) {
        this.movingEdges = new THREE.LineSegments(
          indexedGeometry(this.position, sample, this.color),
          this.edges.material,
        );
        this.movingEdges.name = "roadmap edges while moving";
        this.movingEdges.frustumCulled = false;
        this.group.add(this.movingEdges);
      }
    }
    const nodeIndex = visibleNodeIndex(data.components, visible);
    this.shownNodes = visible === null ? null : nodeIndex;
    this.drawnNodes = this.style.showNodes ? nodeIndex.length : 0;
    if (this.style.showNodes && this.style.nodeShape === "boxes") {
      this.boxes = this.buildBoxes(nodeIndex);
      this.group.add(this.boxes);
    } else if (this.style.showNodes && this.style.nodeShape === "points") {
      this.points = new THREE.Points(
        indexedGeometry(this.position, nodeIndex, this.color),
        new THREE.PointsMaterial({
          vertexColors: true,
          size: this.style.nodeSize,
          sizeAttenuation: false,
        }),
      );
      this.points.name = "roadmap nodes";
      this.points.frustumCulled = false;
      this.group.add(this.points);
      const sample = strided(nodeIndex, 1, MOVING_NODES);
      if (sample !== null) {
        this.movingPoints = new THREE.Points(
          indexedGeometry(this.position, sample, this.color),
          this.points.material,
        );
        this.movingPoints.name = "roadmap nodes while moving";
        this.movingPoints.frustumCulled = false;
        this.group.add(this.movingPoints);
      }
    }
    this.showMoving(this.moving);
    this.rebuildOverlays();
  }

  /** An object that draws nothing but owns the shared node attributes: the other roadmap
   * geometries come and go (see {@link disposeOwn}), and disposing this one when the roadmap
   * goes frees the attributes' GL buffers. */
  private anchorOf(position: THREE.BufferAttribute, color: THREE.BufferAttribute): THREE.Points {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", position);
    geometry.setAttribute("color", color);
    geometry.setDrawRange(0, 0);
    const anchor = new THREE.Points(
      geometry,
      new THREE.PointsMaterial({ vertexColors: true, sizeAttenuation: false }),
    );
    anchor.name = "roadmap attributes";
    anchor.frustumCulled = false;
    return anchor;
  }

  private buildPolylines(
    data: RoadmapBuffer,
    intermediates: RoadmapIntermediatesBuffer,
    visible: Uint8Array | null,
  ): THREE.LineSegments {
    const positions = new Float32Array(3 * (data.nodeCount + intermediates.pointCount));
    positions.set(data.positions);
    positions.set(intermediates.positions, 3 * data.nodeCount);
    const colors = polylineColors(this.color!.array as Float32Array, data.edges, intermediates);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute("color", new THREE.BufferAttribute(colors, 3));
    geometry.setIndex(
      new THREE.BufferAttribute(
        visibleSegments(intermediates, data.edges, data.components, visible),
        1,
      ),
    );
    const lines = new THREE.LineSegments(
      geometry,
      new THREE.LineBasicMaterial({ vertexColors: true }),
    );
    lines.name = "roadmap polylines";
    lines.frustumCulled = false;
    return lines;
  }

  private buildBoxes(rows: Uint32Array): THREE.InstancedMesh {
    const mesh = new THREE.InstancedMesh(
      this.boxGeometry,
      new THREE.MeshLambertMaterial(),
      Math.max(rows.length, 1),
    );
    mesh.count = rows.length;
    mesh.name = "roadmap nodes";
    mesh.frustumCulled = false;
    const positions = this.data!.positions;
    const s = this.style.nodeSize * this.boxUnit;
    const m = mesh.instanceMatrix.array as Float32Array;
    for (let k = 0; k < rows.length; k++) {
      const i = 3 * rows[k]!;
      const o = 16 * k;
      m[o] = s;
      m[o + 5] = s;
      m[o + 10] = s;
      m[o + 12] = positions[i]!;
      m[o + 13] = positions[i + 1]!;
      m[o + 14] = positions[i + 2]!;
      m[o + 15] = 1;
    }
    mesh.instanceMatrix.needsUpdate = true;
    mesh.userData["rows"] = rows;
    mesh.instanceColor = new THREE.InstancedBufferAttribute(
      new Float32Array(3 * Math.max(rows.length, 1)),
      3,
    );
    this.boxes = mesh;
    this.paintBoxes();
    return mesh;
  }

  private paintBoxes(): void {
    const mesh = this.boxes;
    if (mesh === null || mesh.instanceColor === null || this.color === null) return;
    const rows = mesh.userData["rows"] as Uint32Array;
    const source = this.color.array as Float32Array;
    const out = mesh.instanceColor.array as Float32Array;
    for (let k = 0; k < rows.length; k++) {
      const i = 3 * rows[k]!;
      out[3 * k] = source[i]!;
      out[3 * k + 1] = source[i + 1]!;
      out[3 * k + 2] = source[i + 2]!;
    }
    mesh.instanceColor.needsUpdate = true;
  }

  private rebuildOverlays(): void {
    for (const child of [...this.overlays.children]) disposeObject(child);
    this.overlays.clear();
    const data = this.data;
    if (data === null || this.position === null) return;
    const size =
      this.style.nodeShape === "points" ? this.style.nodeSize + 3 : this.style.nodeSize * 6 + 4;
    // Drawn over everything: invalid nodes and edges are mostly inside obstacles.
    const add = (
      pairs: Uint32Array,
      nodes: Uint32Array,
      color: THREE.ColorRepresentation,
      name: string,
    ) => {
      if (pairs.length > 0) {
        const lines = new THREE.LineSegments(
          indexedGeometry(this.position!, pairs),
          new THREE.LineBasicMaterial({ color, depthTest: false }),
        );
        lines.name = `${name} edges`;
        lines.renderOrder = 2;
        this.overlays.add(lines);
      }
      if (nodes.length > 0 && this.style.showNodes) {
        const points = new THREE.Points(
          indexedGeometry(this.position!, nodes),
          new THREE.PointsMaterial({ color, size, sizeAttenuation: false, depthTest: false }),
        );
        points.name = `${name} nodes`;
        points.renderOrder = 2;
        this.overlays.add(points);
      }
    };
    if (this.pathNodes.length > 0) {
      add(pairsOf(data.edges, this.pathEdges), this.pathNodes, this.colors.path, "path");
    }
    if (this.validity !== null && this.validity.nodeCount === data.nodeCount) {
      add(
        flaggedEdges(data.edges, this.validity.edgeValid),
        flaggedNodes(this.validity.nodeValid),
        this.colors.invalid,
        "invalid",
      );
    }
  }

  get currentStyle(): Readonly<RoadmapStyle> {
    return this.style;
  }

  /** Draws the strided samples instead of all edges and nodes while the camera moves. */
  setMoving(moving: boolean): void {
    this.moving = moving;
    this.showMoving(moving);
  }

  private showMoving(moving: boolean): void {
    const swap = (full: THREE.Object3D | null, sample: THREE.Object3D | null) => {
      if (full === null) return;
      full.visible = !(moving && sample !== null);
      if (sample !== null) sample.visible = moving;
    };
    swap(this.edges, this.movingEdges);
    swap(this.points, this.movingPoints);
  }

  /** Whether the edge (a row of the edge pairs) belongs to a shown component. */
  edgeShown(edge: number): boolean {
    const visible = this.style.visibleComponents;
    const data = this.data;
    return (
      visible === null || data === null || visible[data.components[data.edges[2 * edge]!]!] === 1
    );
  }

  invalidCounts(): { nodes: number; edges: number } {
    if (this.validity === null) return { nodes: 0, edges: 0 };
    let nodes = 0;
    let edges = 0;
    for (const v of this.validity.nodeValid) nodes += v ? 0 : 1;
    for (const v of this.validity.edgeValid) edges += v ? 0 : 1;
    return { nodes, edges };
  }

  /** Disposes the main objects; with `last`, the final geometry also frees the shared node
   * attributes (once nothing else draws them). */
  private disposeMain(): void {
    for (const sample of [this.movingEdges, this.movingPoints]) {
      if (sample === null) continue;
      this.group.remove(sample);
      disposeOwn(sample.geometry);
    }
    this.movingEdges = this.movingPoints = null;
    if (this.polylines !== null) {
      this.group.remove(this.polylines);
      this.polylines.geometry.dispose();
      (this.polylines.material as THREE.Material).dispose();
      this.polylines = null;
    }
    for (const object of [this.boxes, this.points, this.edges]) {
      if (object === null) continue;
      this.group.remove(object);
      (object.material as THREE.Material).dispose();
      if (object === this.boxes) this.boxes.dispose();
      else disposeOwn(object.geometry);
    }
    this.edges = this.points = this.boxes = null;
  }

  /** Frees everything, the layer's own box geometry too. */
  dispose(): void {
    this.clear();
    this.boxGeometry.dispose();
  }

  clear(): void {
    this.setSelection([], -1);
    for (const child of [...this.overlays.children]) disposeObject(child);
    this.overlays.clear();
    this.disposeMain();
    if (this.anchor !== null) {
      this.group.remove(this.anchor);
      this.anchor.geometry.dispose(); // frees the shared node attributes' GL buffers
      (this.anchor.material as THREE.Material).dispose();
      this.anchor = null;
    }
    this.data = this.position = this.color = this.validity = this.intermediates = null;
    this.drawnEdges = this.drawnNodes = this.drawnCurved = 0;
    this.shownNodes = null;
  }
}

/** Disposes a geometry's own buffers but not the node position and color attributes it shares
 * with the other roadmap geometries: three.js deletes the GL buffer of every attribute of a
 * disposed geometry, which would leave the others' vertex arrays pointing at deleted buffers. */
function disposeOwn(geometry: THREE.BufferGeometry): void {
  geometry.deleteAttribute("position");
  geometry.deleteAttribute("color");
  geometry.dispose();
}

function disposeObject(object: THREE.Object3D): void {
  const withGeometry = object as Partial<THREE.Mesh>;
  if (withGeometry.geometry !== undefined) disposeOwn(withGeometry.geometry);
  const material = withGeometry.material;
  if (Array.isArray(material)) material.forEach((m) => m.dispose());
  else material?.dispose();
}
