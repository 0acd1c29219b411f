/** Who is in the workspace and what each has selected: the selection in words, as sent to the
 * others over the WebSocket, and the list the toolbar shows. */
import type { HelloMessage } from "@vizmo/shared-schema";
import type { LoadedScene } from "../../api/workspace";
import type { TreeSelection } from "../viewState";
import type { Present } from "./EditToolbar";

export function selectionWords(selection: TreeSelection, scene: LoadedScene | null): string | null {
  const doc = scene?.document;
  const id = (row: number) => scene?.roadmapConfigs?.ids[row] ?? row;
  switch (selection.kind) {
    case "scene":
      return null;
    case "multibody":
    case "body": {
      const index =
        selection.kind === "body" ? doc?.bodies[selection.index]?.multibody : selection.index;
      const m = index === undefined ? undefined : doc?.multibodies[index];
      if (m === undefined) return null;
      return m.label ?? (m.robot !== null ? `robot ${m.robot}` : `multibody ${m.index}`);
    }
    case "roadmap":
      return "the roadmap";
    case "component":
      return `component ${selection.index}`;
    case "node":
      return `node ${id(selection.row)}`;
    case "nodes":
      return `${selection.rows.length} nodes`;
    case "edge": {
      const edges = scene?.roadmap?.edges;
      return edges
        ? `edge ${id(edges[2 * selection.row]!)}–${id(edges[2 * selection.row + 1]!)}`
        : "an edge";
    }
    case "path":
      return "the path";
    case "query":
      return `query ${selection.index + 1}`;
  }
}

/** The people here (from hello or a presence event) with what they last said they selected. */
export function presentList(
  users: HelloMessage["users"],
  selections: ReadonlyMap<string, string | null>,
): Present[] {
  return users.map((u) => ({
    username: u.username,
    selection: selections.get(u.username) ?? null,
  }));
}
