/** The view's context menu: what can be done to what was right-clicked (a node, an edge, an
 * obstacle, a robot) or, on nothing, to the view. */
import { Menu } from "@mantine/core";
import type { LoadedScene } from "../../api/workspace";
import {
  connectNodes,
  duplicateMultibody,
  mergeNodes,
  removeEdges,
  removeMultibody,
  removeNodes,
} from "../../edit/commands";
import { deletionShiftsPath } from "../../edit/sceneBodies";
import type { Pick, Viewer } from "../../scene/viewer";
import type { TreeSelection } from "../viewState";
import type { Editing } from "./useEditing";

export interface ContextAt {
  pick: Pick;
  x: number;
  y: number;
}

/** The node rows selected now (one node or several). */
function selectedRows(selection: TreeSelection): number[] {
  if (selection.kind === "node") return [selection.row];
  return selection.kind === "nodes" ? selection.rows : [];
}

export function ContextMenu({
  at,
  onClose,
  viewer,
  scene,
  editing,
  selection,
  onSelect,
}: {
  at: ContextAt | null;
  onClose: () => void;
  viewer: Viewer;
  scene: LoadedScene;
  editing: Editing;
  selection: TreeSelection;
  onSelect: (selection: TreeSelection) => void;
}) {
  const pick = at?.pick ?? null;
  const map = scene.files.map;
  const ids = scene.roadmapConfigs?.ids;
  const idOf = (row: number) => ids?.[row] ?? row;
  const can = editing.canEdit;
  const items: { label: string; run: () => void; danger?: boolean }[] = [];
  if (pick?.kind === "node" && map && ids) {
    const id = idOf(pick.row);
    const others = selectedRows(selection).filter((r) => r !== pick.row);
    items.push({
      label: `Select node ${id}`,
      run: () => onSelect({ kind: "node", row: pick.row }),
    });
    if (can && others.length === 1)
      items.push({
        label: `Connect to node ${idOf(others[0]!)}`,
        run: () => void editing.run(connectNodes(map, idOf(others[0]!), id)),
      });
    if (can && others.length > 0)
      items.push({
        label: `Merge the selected nodes into ${id}`,
        run: () => void editing.run(mergeNodes(map, id, others.map(idOf))),
      });
    if (can)
      items.push({
        label: `Delete node ${id}`,
        danger: true,
        run: () => void editing.run(removeNodes(map, [id])),
      });
  } else if (pick?.kind === "edge" && map && ids) {
    items.push({ label: "Select the edge", run: () => onSelect({ kind: "edge", row: pick.row }) });
    if (can)
      items.push({
        label: `Delete edge ${idOf(pick.from)}–${idOf(pick.to)}`,
        danger: true,
        run: () => void editing.run(removeEdges(map, [[idOf(pick.from), idOf(pick.to)]])),
      });
  } else if (pick?.kind === "body") {
    const index = scene.document.bodies[pick.index]?.multibody;
    const multibody = index === undefined ? undefined : scene.document.multibodies[index];
    const env = editing.environment;
    if (multibody !== undefined) {
      const robot = multibody.robot !== null;
      items.push({
        label: robot ? "Edit the robot's pose" : "Edit the obstacle",
        run: () => onSelect({ kind: "multibody", index: multibody.index }),
      });
      if (can && !robot && env !== null) {
        const [lo, hi] = scene.document.bounds as [number[], number[]];
        const step = Math.max(...hi.map((h, k) => h - lo[k]!)) / 10 || 1;
        items.push({
          label: "Duplicate",
          run: () =>
            void editing.run(
              duplicateMultibody(env, scene.files.env, multibody.index, [step, 0, 0]),
            ),
        });
        if (!deletionShiftsPath(scene.document, multibody.index))
          items.push({
            label: "Delete",
            danger: true,
            run: () => void editing.run(removeMultibody(env, scene.files.env, multibody.index)),
          });
      }
    }
  }
  items.push({ label: "Fit the camera", run: () => viewer.fitCamera() });
  return (
    <Menu opened={at !== null} onClose={onClose} position="bottom-start" withinPortal>
      <Menu.Target>
        <div
          style={{ position: "absolute", left: at?.x ?? 0, top: at?.y ?? 0, width: 1, height: 1 }}
        />
      </Menu.Target>
      <Menu.Dropdown data-testid="context-menu">
        {items.map((item) => (
          <Menu.Item
            key={item.label}
            color={item.danger ? "red" : undefined}
            onClick={() => {
              item.run();
              onClose();
            }}
          >
            {item.label}
          </Menu.Item>
        ))}
      </Menu.Dropdown>
    </Menu>
  );
}
