/**
 * The selection carried over a reload of the same files (after an edit): nodes and edges are
 * rows of the roadmap buffers, and rows move when nodes are deleted or merged, so they are
 * found again by their node ids; a multibody or body by its index, while it still exists.
 * What is gone is no longer selected.
 */
import type { LoadedScene } from "../api/workspace";
import type { TreeSelection } from "./viewState";

function rowsById(scene: LoadedScene): Map<number, number> | null {
  const ids = scene.roadmapConfigs?.ids;
  return ids ? new Map(Array.from(ids, (id, row) => [id, row])) : null;
}

export function remapSelection(
  selection: TreeSelection,
  before: LoadedScene | null,
  after: LoadedScene,
): TreeSelection {
  const none: TreeSelection = { kind: "scene" };
  const doc = after.document;
  switch (selection.kind) {
    case "multibody":
      return selection.index < doc.multibodies.length ? selection : none;
    case "body":
      return selection.index < doc.bodies.length ? selection : none;
    case "query":
      return selection.index < doc.queries.length ? selection : none;
    case "component":
      return selection.index < (doc.roadmap?.components ?? 0) ? selection : none;
    case "node":
    case "nodes":
    case "edge":
      break;
    default:
      return selection;
  }
  const oldIds = before?.roadmapConfigs?.ids;
  const rows = rowsById(after);
  if (oldIds === undefined || rows === null) return none;
  const row = (old: number) => rows.get(oldIds[old] ?? -1);
  if (selection.kind === "node") {
    const found = row(selection.row);
    return found === undefined ? none : { kind: "node", row: found };
  }
  if (selection.kind === "nodes") {
    const found = selection.rows.map(row).filter((r): r is number => r !== undefined);
    if (found.length === 0) return none;
    return found.length === 1 ? { kind: "node", row: found[0]! } : { kind: "nodes", rows: found };
  }
  const oldEdges = before?.roadmap?.edges;
  const edges = after.roadmap?.edges;
  if (oldEdges === undefined || edges === undefined) return none;
  const a = row(oldEdges[2 * selection.row]!);
  const b = row(oldEdges[2 * selection.row + 1]!);
  for (let e = 0; e < edges.length / 2; e++) {
    const [u, v] = [edges[2 * e], edges[2 * e + 1]];
    if ((u === a && v === b) || (u === b && v === a)) return { kind: "edge", row: e };
  }
  return none;
}
