/** The C-space projection plot: the roadmap on two DOFs the user picks, colored as in the 3D
 * view, its selection shared with the view and the tree. */
import { Group, Modal, Select } from "@mantine/core";
import { useEffect, useState } from "react";
import type { LoadedScene } from "../api/workspace";
import { CSpacePlot } from "../scene/cspace-plot";
import type { Viewer } from "../scene/viewer";
import type { TreeSelection, ViewOptions } from "./viewState";

interface Props {
  opened: boolean;
  onClose: () => void;
  viewer: Viewer | null;
  scene: LoadedScene | null;
  palette: Float32Array;
  options: ViewOptions;
  selection: TreeSelection;
  onSelect: (selection: TreeSelection) => void;
  /** The plot while the dialog shows it. */
  plot: React.RefObject<CSpacePlot | null>;
}

export function CSpaceDialog({
  opened,
  onClose,
  scene,
  palette,
  options,
  selection,
  onSelect,
  plot,
}: Props) {
  const [canvas, setCanvas] = useState<HTMLCanvasElement | null>(null);
  const [axes, setAxes] = useState<[number, number]>([0, 1]);
  const robot = scene?.document.multibodies.find((m) => m.robot === scene.document.roadmap?.robot);
  const dofs = robot?.dofs ?? [];

  useEffect(() => {
    if (canvas === null || scene?.roadmap == null || scene.roadmapConfigs === null) return;
    const made = new CSpacePlot(canvas);
    made.setRoadmap({
      configs: scene.roadmapConfigs.configs,
      dofs: scene.roadmapConfigs.dofs,
      edges: scene.roadmap.edges,
      components: scene.roadmap.components,
      dofNames: dofs.map((d) => d.name),
      dofBounds: dofs.map((d) => ({ lower: d.lower, upper: d.upper })),
    });
    plot.current = made;
    return () => {
      made.dispose();
      plot.current = null;
    };
  }, [canvas, scene]);

  useEffect(() => {
    const p = plot.current;
    if (p === null || scene?.roadmap == null) return;
    if (axes[0] < (scene.roadmapConfigs?.dofs ?? 0) && axes[1] < (scene.roadmapConfigs?.dofs ?? 0))
      p.setAxes(axes[0], axes[1]);
    p.setNodeColors(nodeColorsOf(scene.roadmap.components, palette));
    p.setVisibleComponents(options.visibleComponents);
    p.setHighlight(Uint32Array.from(scene.document.roadmap?.path_nodes ?? []));
    p.setSelection(selection.kind === "node" ? selection.row : -1);
    p.onSelect = (node) => node >= 0 && onSelect({ kind: "node", row: node });
  }, [canvas, scene, axes, palette, options.visibleComponents, selection, onSelect]);

  const choices = dofs.map((d, i) => ({ value: String(i), label: d.name }));
  return (
    <Modal opened={opened} onClose={onClose} title="C-space projection" size="xl">
      <Group grow mb="xs">
        <Select
          label="Horizontal DOF"
          data={choices}
          value={String(axes[0])}
          onChange={(v) => v && setAxes([Number(v), axes[1]])}
          allowDeselect={false}
        />
        <Select
          label="Vertical DOF"
          data={choices}
          value={String(axes[1])}
          onChange={(v) => v && setAxes([axes[0], Number(v)])}
          allowDeselect={false}
        />
      </Group>
      <canvas
        ref={(c) => {
          setCanvas(c);
          if (c) requestAnimationFrame(() => plot.current?.resize());
        }}
        data-testid="cspace-plot"
        style={{ width: "100%", height: 480, display: "block" }}
      />
    </Modal>
  );
}

function nodeColorsOf(components: Uint32Array, palette: Float32Array): Float32Array {
  const out = new Float32Array(3 * components.length);
  for (let i = 0; i < components.length; i++)
    out.set(palette.subarray(3 * components[i]!, 3 * components[i]! + 3), 3 * i);
  return out;
}
