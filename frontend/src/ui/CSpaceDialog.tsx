/** The C-space projection plot: the roadmap on two DOFs the user picks, colored as in the 3D
 * view, its selection shared with the view and the tree. */
import { Group, Modal, Select } from "@mantine/core";
import { useCallback, useEffect, useMemo, useState } from "react";
import type { LoadedScene } from "../api/workspace";
import { nodeColors } from "../scene/colors";
import { CSpacePlot } from "../scene/cspace-plot";
import type { TreeSelection, ViewOptions } from "./viewState";

interface Props {
  opened: boolean;
  onClose: () => void;
  scene: LoadedScene | null;
  /** (components, 3) sRGB colors of the components as drawn. */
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
  const [made, setMade] = useState<CSpacePlot | null>(null);
  const [axes, setAxes] = useState<[number, number]>([0, 1]);
  const robot = scene?.document.multibodies.find((m) => m.robot === scene.document.roadmap?.robot);
  const dofs = useMemo(() => robot?.dofs ?? [], [robot]);
  const canvasRef = useCallback((element: HTMLCanvasElement | null) => setCanvas(element), []);

  useEffect(() => {
    if (canvas === null || scene?.roadmap == null || scene.roadmapConfigs === null) return;
    const created = new CSpacePlot(canvas);
    created.setRoadmap({
      configs: scene.roadmapConfigs.configs,
      dofs: scene.roadmapConfigs.dofs,
      edges: scene.roadmap.edges,
      components: scene.roadmap.components,
      dofNames: dofs.map((d) => d.name),
      dofBounds: dofs.map((d) => ({ lower: d.lower, upper: d.upper })),
    });
    created.setHighlight(Uint32Array.from(scene.document.roadmap?.path_sequence ?? []));
    const resized = new ResizeObserver(() => created.resize());
    resized.observe(canvas);
    plot.current = created;
    setMade(created);
    return () => {
      resized.disconnect();
      created.dispose();
      plot.current = null;
      setMade(null);
    };
  }, [canvas, scene, dofs, plot]);

  const count = scene?.roadmapConfigs?.dofs ?? 0;
  useEffect(() => {
    if (made !== null && axes[0] < count && axes[1] < count) made.setAxes(axes[0], axes[1]);
  }, [made, axes, count]);

  useEffect(() => {
    if (made !== null && scene?.roadmap)
      made.setNodeColors(nodeColors(scene.roadmap.components, palette));
  }, [made, scene, palette]);

  useEffect(
    () => made?.setVisibleComponents(options.visibleComponents),
    [made, options.visibleComponents],
  );

  useEffect(
    () => made?.setSelection(selection.kind === "node" ? selection.row : -1),
    [made, selection],
  );

  useEffect(() => {
    if (made !== null) made.onSelect = (node) => node >= 0 && onSelect({ kind: "node", row: node });
  }, [made, onSelect]);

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
        ref={canvasRef}
        data-testid="cspace-plot"
        style={{ width: "100%", height: 480, display: "block" }}
      />
    </Modal>
  );
}
