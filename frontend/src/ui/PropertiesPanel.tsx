/** Properties of what the tree, the view or the plot selected. */
import { errorText } from "../api/http";
import {
  Button,
  ColorInput,
  Group,
  NumberInput,
  SegmentedControl,
  Select,
  Slider,
  Stack,
  Switch,
  Table,
  Text,
  Title,
} from "@mantine/core";
import { memo, useEffect, useMemo, useRef, useState, type ReactNode } from "react";
import type { RoadmapValidityBuffer } from "../api/buffers";
import {
  getEdgeFrames,
  getRoadmapEdge,
  getRoadmapNode,
  type LoadedScene,
  type RoadmapEdgeInfo,
  type RoadmapNodeInfo,
} from "../api/workspace";
import type { RenderMode } from "../scene/bodies";
import { hexToRgb, rgbToHex, type RGB } from "../scene/colors";
import { waypointLabel } from "../scene/queries";
import type { NodeShape } from "../scene/roadmap";
import type { BoundsMode, Viewer } from "../scene/viewer";
import { formatConfiguration, formatNumber, row } from "./format";
import { paletteColor } from "./ObjectTree";
import type { TreeSelection, ViewOptions } from "./viewState";

interface Props {
  viewer: Viewer | null;
  workspace: string;
  scene: LoadedScene | null;
  options: ViewOptions;
  onChange: (patch: Partial<ViewOptions>) => void;
  selection: TreeSelection;
  onSelect: (selection: TreeSelection) => void;
  roadmapValidity: RoadmapValidityBuffer | null;
  palette: Float32Array;
}

function Rows({ rows }: { rows: [string, ReactNode][] }) {
  return (
    <Table withRowBorders={false} verticalSpacing={2} fz="xs">
      <Table.Tbody>
        {rows.map(([key, value]) => (
          <Table.Tr key={key}>
            <Table.Td c="dimmed" w={90}>
              {key}
            </Table.Td>
            <Table.Td style={{ wordBreak: "break-all" }}>{value}</Table.Td>
          </Table.Tr>
        ))}
      </Table.Tbody>
    </Table>
  );
}

function ColorField({
  label,
  value,
  onChange,
}: {
  label: string;
  value: RGB;
  onChange: (rgb: RGB) => void;
}) {
  return (
    <ColorInput
      size="xs"
      label={label}
      value={rgbToHex(value)}
      onChange={(hex) => /^#[0-9a-f]{6}$/i.test(hex) && onChange(hexToRgb(hex))}
    />
  );
}

type Flag = {
  [K in keyof ViewOptions]: ViewOptions[K] extends boolean ? K : never;
}[keyof ViewOptions];

/** A switch for one of the on/off view options. */
function OptionSwitch({
  label,
  name,
  options,
  onChange,
}: {
  label: string;
  name: Flag;
  options: ViewOptions;
  onChange: (patch: Partial<ViewOptions>) => void;
}) {
  return (
    <Switch
      size="xs"
      label={label}
      checked={options[name]}
      onChange={(e) => onChange({ [name]: e.currentTarget.checked })}
    />
  );
}

type Color = {
  [K in keyof ViewOptions]: ViewOptions[K] extends RGB ? K : never;
}[keyof ViewOptions];

/** A color field for one of the colors of the view options. */
function OptionColor({
  label,
  name,
  options,
  onChange,
}: {
  label: string;
  name: Color;
  options: ViewOptions;
  onChange: (patch: Partial<ViewOptions>) => void;
}) {
  return (
    <ColorField label={label} value={options[name]} onChange={(rgb) => onChange({ [name]: rgb })} />
  );
}

const RENDER_MODES: RenderMode[] = ["solid", "wire", "hidden"];

function BodyModes({ viewer, bodies }: { viewer: Viewer | null; bodies: number[] }) {
  const [mode, setMode] = useState<RenderMode>(viewer?.bodies.modeOf(bodies[0] ?? -1) ?? "solid");
  return (
    <SegmentedControl
      size="xs"
      value={mode}
      data={RENDER_MODES}
      onChange={(value) => {
        setMode(value as RenderMode);
        viewer?.setBodyMode(bodies, value as RenderMode);
      }}
    />
  );
}

function BodyColor({ viewer, bodies }: { viewer: Viewer | null; bodies: number[] }) {
  const [value, setValue] = useState<RGB>(
    viewer?.bodies.colorOf(bodies[0] ?? -1) ?? [0.6, 0.6, 0.6],
  );
  return (
    <ColorField
      label="Color"
      value={value}
      onChange={(rgb) => {
        setValue(rgb);
        viewer?.setBodyColor(bodies, rgb);
      }}
    />
  );
}

export const PropertiesPanel = memo(function PropertiesPanel(props: Props) {
  const { viewer, scene, options, onChange, selection } = props;
  if (scene === null) return null;
  const doc = scene.document;
  switch (selection.kind) {
    case "scene":
      return (
        <Stack gap="xs">
          <Title order={5}>Scene</Title>
          <Rows
            rows={[
              ["environment", scene.files.env],
              ["roadmap", scene.files.map ?? "—"],
              ["path", scene.files.path ?? "—"],
              ["query", scene.files.query ?? "—"],
              ["bodies", doc.bodies.length],
            ]}
          />
          <OptionSwitch label="Grid" name="grid" options={options} onChange={onChange} />
          <OptionSwitch label="Axes" name="axes" options={options} onChange={onChange} />
          <Select
            size="xs"
            label="Bounding box"
            value={options.bounds}
            data={[
              { value: "file", label: "the file's (else computed)" },
              { value: "computed", label: "computed from the bodies" },
              { value: "hidden", label: "hidden" },
            ]}
            onChange={(v) => v && onChange({ bounds: v as BoundsMode })}
          />
          <Select
            size="xs"
            label="Body colors"
            value={options.bodyColoring}
            data={[
              { value: "file", label: "from the file" },
              { value: "colormap", label: "color map" },
            ]}
            onChange={(v) => v && onChange({ bodyColoring: v as "file" | "colormap" })}
          />
          <OptionColor label="Background" name="background" options={options} onChange={onChange} />
          <OptionSwitch label="Text labels" name="showHud" options={options} onChange={onChange} />
        </Stack>
      );
    case "multibody": {
      const m = doc.multibodies[selection.index]!;
      return (
        <Stack gap="xs" key={`m${selection.index}`}>
          <Title order={5}>{m.robot !== null ? `Robot ${m.robot}` : `Obstacle ${m.index}`}</Title>
          <Rows
            rows={[
              ["kind", m.kind + (m.moving ? " (moving)" : "")],
              ["label", m.label ?? "—"],
              ["links", m.bodies.length],
              ["DOFs", m.dofs.map((d) => d.name).join(" ") || "—"],
              [
                "configuration",
                m.configuration
                  ? formatConfiguration(
                      m.configuration,
                      m.dofs.map((d) => d.name),
                    )
                  : "—",
              ],
            ]}
          />
          <BodyModes viewer={viewer} bodies={m.bodies} />
          <BodyColor viewer={viewer} bodies={m.bodies} />
        </Stack>
      );
    }
    case "body": {
      const b = doc.bodies[selection.index]!;
      const mesh = doc.meshes.find((x) => x.key === b.mesh);
      return (
        <Stack gap="xs" key={`b${selection.index}`}>
          <Title order={5}>{b.name}</Title>
          <Rows
            rows={[
              ["mesh", b.mesh],
              ["vertices", mesh?.vertex_count ?? 0],
              ["triangles", mesh?.triangle_count ?? 0],
              ["texture", b.texture ?? "—"],
            ]}
          />
          <BodyModes viewer={viewer} bodies={[selection.index]} />
          <BodyColor viewer={viewer} bodies={[selection.index]} />
        </Stack>
      );
    }
    case "roadmap":
      return <RoadmapProperties {...props} />;
    case "component":
      return <ComponentProperties {...props} component={selection.index} />;
    case "node":
      return <NodeProperties {...props} row={selection.row} />;
    case "edge":
      return <EdgeProperties {...props} row={selection.row} />;
    case "path":
      return (
        <Stack gap="xs">
          <Title order={5}>Path</Title>
          <Rows
            rows={[
              ["frames", doc.path?.frames ?? 0],
              ["robots", doc.path?.robots.join(", ") ?? "—"],
              ["roadmap nodes", doc.roadmap?.path_nodes.length ?? "—"],
            ]}
          />
          <OptionSwitch label="Show ghosts" name="showPath" options={options} onChange={onChange} />
          <NumberInput
            size="xs"
            label="A ghost every k frames"
            min={1}
            value={options.ghostEvery}
            onChange={(v) => typeof v === "number" && v >= 1 && onChange({ ghostEvery: v })}
          />
          <OptionColor
            label="Gradient from"
            name="ghostFrom"
            options={options}
            onChange={onChange}
          />
          <OptionColor label="Gradient to" name="ghostTo" options={options} onChange={onChange} />
        </Stack>
      );
    case "query": {
      const q = doc.queries[selection.index];
      return (
        <Stack gap="xs">
          <Title order={5}>Query {selection.index + 1}</Title>
          {Object.entries(q?.waypoints ?? {}).map(([robot, waypoints]) => (
            <Rows
              key={robot}
              rows={waypoints.map((w, i): [string, ReactNode] => [
                `robot ${robot} ${waypointLabel(0, i, waypoints.length, 1)}`,
                formatConfiguration(w),
              ])}
            />
          ))}
          <OptionSwitch
            label="Labels"
            name="showQueryLabels"
            options={options}
            onChange={onChange}
          />
          <OptionColor label="Start" name="startColor" options={options} onChange={onChange} />
          <OptionColor
            label="Waypoints"
            name="waypointColor"
            options={options}
            onChange={onChange}
          />
          <OptionColor label="Goal" name="goalColor" options={options} onChange={onChange} />
        </Stack>
      );
    }
  }
});

function invalidCount(valid: Uint8Array): number {
  let n = 0;
  for (const v of valid) n += v ? 0 : 1;
  return n;
}

function RoadmapProperties({ scene, options, onChange, onSelect, roadmapValidity }: Props) {
  const r = scene!.document.roadmap!;
  const invalidNodes = useMemo(
    () => roadmapValidity && invalidCount(roadmapValidity.nodeValid),
    [roadmapValidity],
  );
  const invalidEdges = useMemo(
    () => roadmapValidity && invalidCount(roadmapValidity.edgeValid),
    [roadmapValidity],
  );
  return (
    <Stack gap="xs">
      <Title order={5}>Roadmap</Title>
      <Rows
        rows={[
          ["nodes", r.nodes],
          ["edges", r.edges],
          ["components", r.components],
          ["largest", r.component_sizes[0] ?? 0],
          ["path nodes", r.path_nodes.length],
          [
            "invalid",
            invalidNodes === null
              ? "not checked (Collision check)"
              : `${invalidNodes} nodes, ${invalidEdges} edges`,
          ],
        ]}
      />
      <OptionSwitch label="Nodes" name="showNodes" options={options} onChange={onChange} />
      <OptionSwitch label="Edges" name="showEdges" options={options} onChange={onChange} />
      <SegmentedControl
        size="xs"
        value={options.nodeShape}
        data={[
          { value: "points", label: "points" },
          { value: "boxes", label: "boxes" },
          { value: "robots", label: "robots" },
        ]}
        onChange={(v) => onChange({ nodeShape: v as NodeShape, nodeSize: v === "boxes" ? 1 : 3 })}
      />
      <Text size="xs">Node size</Text>
      <Slider
        size="xs"
        min={options.nodeShape === "boxes" ? 0.1 : 1}
        max={options.nodeShape === "boxes" ? 5 : 12}
        step={options.nodeShape === "boxes" ? 0.1 : 1}
        value={options.nodeSize}
        onChange={(nodeSize) => onChange({ nodeSize })}
        thumbLabel="Node size"
      />
      <SegmentedControl
        size="xs"
        value={options.coloring.mode}
        data={[
          { value: "random", label: "random colors" },
          { value: "single", label: "one color" },
        ]}
        onChange={(v) =>
          onChange({
            coloring:
              v === "single"
                ? { mode: "single", color: [0.8, 0.8, 0.3] }
                : { mode: "random", seed: 1 },
            componentColors: new Map(),
          })
        }
      />
      {options.coloring.mode === "single" && (
        <ColorField
          label="Color"
          value={options.coloring.color}
          onChange={(color) => onChange({ coloring: { mode: "single", color } })}
        />
      )}
      {options.coloring.mode === "random" && (
        <NumberInput
          size="xs"
          label="Color seed"
          value={options.coloring.seed}
          onChange={(v) =>
            typeof v === "number" && onChange({ coloring: { mode: "random", seed: v } })
          }
        />
      )}
      <Group gap="xs">
        <Button
          size="compact-xs"
          variant="default"
          onClick={() => onChange({ visibleComponents: null })}
        >
          Show all components
        </Button>
      </Group>
      <NumberInput
        size="xs"
        label={`Component (0 to ${r.components - 1}, largest first)`}
        min={0}
        max={Math.max(r.components - 1, 0)}
        placeholder="go to a component"
        onKeyDown={(e) => {
          const index = Number(e.currentTarget.value);
          if (e.key === "Enter" && Number.isInteger(index) && index >= 0 && index < r.components) {
            onSelect({ kind: "component", index });
          }
        }}
      />
    </Stack>
  );
}

function ComponentProperties({
  scene,
  options,
  onChange,
  palette,
  component,
}: Props & { component: number }) {
  const r = scene!.document.roadmap!;
  const onlyThis = () => {
    const visible = new Uint8Array(r.components);
    visible[component] = 1;
    onChange({ visibleComponents: visible });
  };
  return (
    <Stack gap="xs" key={`c${component}`}>
      <Title order={5}>Component {component}</Title>
      <Rows rows={[["nodes", r.component_sizes[component] ?? 0]]} />
      <ColorField
        label="Color"
        value={paletteColor(palette, component)}
        onChange={(rgb) =>
          onChange({ componentColors: new Map(options.componentColors).set(component, rgb) })
        }
      />
      <Button size="compact-xs" variant="default" onClick={onlyThis}>
        Show only this component
      </Button>
    </Stack>
  );
}

function useLoaded<T>(load: () => Promise<T>, key: unknown[]): [T | null, string | null] {
  const [value, setValue] = useState<T | null>(null);
  const [error, setError] = useState<string | null>(null);
  useEffect(() => {
    let live = true;
    setValue(null);
    setError(null);
    load().then(
      (v) => live && setValue(v),
      (e: unknown) => live && setError(errorText(e)),
    );
    return () => {
      live = false;
    };
  }, key);
  return [value, error];
}

function dofNames(scene: LoadedScene): string[] {
  const robot = scene.document.roadmap?.robot;
  return scene.document.multibodies.find((m) => m.robot === robot)?.dofs.map((d) => d.name) ?? [];
}

function NodeProperties({ workspace, scene, row: node, roadmapValidity }: Props & { row: number }) {
  const [info, error] = useLoaded<RoadmapNodeInfo>(
    () => getRoadmapNode(workspace, scene!.files, node),
    [workspace, scene, node],
  );
  const configs = scene!.roadmapConfigs;
  const valid = roadmapValidity
    ? roadmapValidity.nodeValid[node]
      ? "valid"
      : "invalid"
    : "not checked";
  return (
    <Stack gap="xs" data-testid="node-properties">
      <Title order={5}>Node {info?.id ?? ""}</Title>
      <Rows
        rows={[
          ["row", node],
          ["id", info?.id ?? "…"],
          ["component", scene!.roadmap?.components[node] ?? "—"],
          ["degree", info?.degree ?? "…"],
          [
            "configuration",
            configs
              ? formatConfiguration(row(configs.configs, configs.dofs, node), dofNames(scene!))
              : "—",
          ],
          ["validity", valid],
        ]}
      />
      {error && <Text c="red">{error}</Text>}
    </Stack>
  );
}

function EdgeProperties({
  viewer,
  workspace,
  scene,
  row: edge,
  roadmapValidity,
}: Props & { row: number }) {
  const [info, error] = useLoaded<RoadmapEdgeInfo>(
    () => getRoadmapEdge(workspace, scene!.files, edge),
    [workspace, scene, edge],
  );
  const [animating, setAnimating] = useState(false);
  const [failed, setFailed] = useState<string | null>(null);
  const played = useRef(false);
  const valid = roadmapValidity
    ? roadmapValidity.edgeValid[edge]
      ? "valid"
      : "invalid"
    : "not checked";
  // Leaving the edge (another selection) goes back to the path.
  useEffect(
    () => () => {
      if (played.current) viewer?.playFrames(null);
    },
    [viewer, edge],
  );
  const animate = async () => {
    if (viewer === null || scene === null) return;
    setAnimating(true);
    setFailed(null);
    try {
      viewer.playFrames(await getEdgeFrames(workspace, scene.files, edge));
      played.current = true;
    } catch (e) {
      setFailed(errorText(e));
    } finally {
      setAnimating(false);
    }
  };
  const from = scene!.roadmap?.edges[2 * edge];
  return (
    <Stack gap="xs" data-testid="edge-properties">
      <Title order={5}>Edge {edge}</Title>
      <Rows
        rows={[
          ["from", info ? `node ${info.from_id} (row ${info.from_row})` : "…"],
          ["to", info ? `node ${info.to_id} (row ${info.to_row})` : "…"],
          ["weight", info?.weight == null ? "—" : formatNumber(info.weight)],
          ["intermediates", info?.intermediates ?? "…"],
          ["component", from === undefined ? "—" : (scene!.roadmap?.components[from] ?? "—")],
          ["validity", valid],
        ]}
      />
      {(error ?? failed) && <Text c="red">{error ?? failed}</Text>}
      <Group gap="xs">
        <Button size="compact-xs" loading={animating} onClick={animate}>
          Animate the robot along it
        </Button>
        <Button
          size="compact-xs"
          variant="default"
          onClick={() => {
            played.current = false;
            viewer?.playFrames(null);
          }}
        >
          Back to the path
        </Button>
      </Group>
    </Stack>
  );
}
