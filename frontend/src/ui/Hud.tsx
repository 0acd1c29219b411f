/** Text over the view: file names, roadmap size, links, the selected configuration. */
import type { LoadedScene } from "../api/workspace";
import { formatConfiguration, row } from "./format";
import type { TreeSelection } from "./viewState";

export function Hud({
  scene,
  selection,
  frame,
}: {
  scene: LoadedScene;
  selection: TreeSelection;
  frame: number;
}) {
  const doc = scene.document;
  const lines: string[] = [];
  const files = scene.files;
  lines.push([files.env, files.map, files.path, files.query].filter(Boolean).join("  "));
  const robots = doc.multibodies.filter((m) => m.robot !== null);
  lines.push(
    robots
      .map(
        (m) => `${m.label ?? `robot ${m.robot}`}: ${m.bodies.length} links, ${m.dofs.length} DOFs`,
      )
      .join("; "),
  );
  if (doc.roadmap)
    lines.push(
      `roadmap: ${doc.roadmap.nodes} nodes, ${doc.roadmap.edges} edges, ${doc.roadmap.components} components`,
    );
  if (doc.path) lines.push(`path: frame ${frame + 1} / ${doc.path.frames}`);
  const configs = scene.roadmapConfigs;
  const dofNames =
    robots.find((m) => m.robot === doc.roadmap?.robot)?.dofs.map((d) => d.name) ?? [];
  if (selection.kind === "node" && configs) {
    lines.push(
      `node ${selection.row}: ${formatConfiguration(row(configs.configs, configs.dofs, selection.row), dofNames)}`,
    );
  }
  return (
    <div className="vizmo-hud" data-testid="hud">
      {lines.join("\n")}
    </div>
  );
}
