/** What the panels choose to show, as plain data the page keeps and pushes to the viewer. */
import type { BodyColoring } from "../scene/bodies";
import type { RGB } from "../scene/colors";
import type { NodeShape } from "../scene/roadmap";
import type { BoundsMode } from "../scene/viewer";

export interface ViewOptions {
  showBodies: boolean;
  showRoadmap: boolean;
  showNodes: boolean;
  showEdges: boolean;
  showPath: boolean;
  showQueries: boolean;
  showQueryLabels: boolean;
  showHud: boolean;
  nodeShape: NodeShape;
  nodeSize: number;
  coloring: { mode: "random"; seed: number } | { mode: "single"; color: RGB };
  /** Per component, 1 = shown; null: all. */
  visibleComponents: Uint8Array | null;
  componentColors: Map<number, RGB>;
  ghostEvery: number;
  ghostFrom: RGB;
  ghostTo: RGB;
  background: RGB;
  grid: boolean;
  axes: boolean;
  bounds: BoundsMode;
  bodyColoring: BodyColoring;
  startColor: RGB;
  waypointColor: RGB;
  goalColor: RGB;
}

/** What the object tree and the properties panel have selected. */
export type TreeSelection =
  | { kind: "scene" }
  | { kind: "multibody"; index: number }
  | { kind: "body"; index: number }
  | { kind: "roadmap" }
  | { kind: "component"; index: number }
  | { kind: "node"; row: number }
  /** Several nodes (shift-click, box selection), for edits of them all. */
  | { kind: "nodes"; rows: number[] }
  | { kind: "edge"; row: number }
  | { kind: "path" }
  | { kind: "query"; index: number };
