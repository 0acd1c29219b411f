/**
 * The editing half of the properties: what can be done to the selection. A robot: its pose
 * (kept in the page, the start of new nodes and waypoints); an obstacle; a roadmap node (its
 * configuration), nodes (connect, merge, delete), an edge; the path's current frame; a
 * query's waypoints; the environment as a whole when nothing is selected.
 */
import { Divider, Group, SegmentedControl, Select, Stack, Text, Title } from "@mantine/core";
import { useEffect, useState } from "react";
import { asRows, getPathFrame, type PathFrame } from "../../api/edits";
import { errorText } from "../../api/http";
import type { LoadedScene, PathValidity } from "../../api/workspace";
import {
  addNodes,
  connectNodes,
  mergeNodes,
  moveNode,
  putFrames,
  putQuery,
  removeEdges,
  removeFrames,
  removeNodes,
  removeQuery,
  type Rows,
} from "../../edit/commands";
import type { Viewer } from "../../scene/viewer";
import { waypointLabel } from "../../scene/queries";
import type { TreeSelection } from "../viewState";
import { ConfigEditor } from "./ConfigEditor";
import { EnvironmentEditor } from "./EnvironmentEditor";
import { ObstacleEditor } from "./ObstacleEditor";
import { Act } from "./Act";
import type { SaveAsTarget } from "./SaveControls";
import type { Editing } from "./useEditing";

export interface EditPanelProps {
  viewer: Viewer;
  scene: LoadedScene;
  editing: Editing;
  selection: TreeSelection;
  onSelect: (selection: TreeSelection) => void;
  frame: number;
  playing: boolean;
  liveCollision: boolean;
  paths: readonly string[];
  onPathValidity: (validity: PathValidity | null) => void;
  onBuildRobot: () => void;
  onSaveAs: (target: SaveAsTarget) => void;
}

/** The robots' poses the user set (robot index -> configuration), from the scene's at first. */
type Poses = Record<number, number[]>;

function nodeConfig(scene: LoadedScene, row: number): number[] {
  const c = scene.roadmapConfigs!;
  return Array.from(c.configs.subarray(row * c.dofs, (row + 1) * c.dofs));
}

function nodeId(scene: LoadedScene, row: number): number {
  return scene.roadmapConfigs!.ids[row]!;
}

/** The DOFs of the joints that move a body of a multibody (a picked link: its joint). */
export function jointDofsOf(
  joints: readonly { child: number }[],
  dofs: readonly { name: string }[],
  body: number,
): string[] {
  const moving = joints.flatMap((j, k) => (j.child === body ? [`j${k}`] : []));
  return dofs
    .map((d) => d.name)
    .filter((name) => moving.some((j) => name === j || name.startsWith(`${j}.`)));
}

function RobotPose({
  props,
  robot,
  pose,
  onPose,
  focused,
}: {
  props: EditPanelProps;
  robot: number;
  pose: number[];
  onPose: (pose: number[]) => void;
  focused: string[];
}) {
  const { viewer, scene, editing, liveCollision } = props;
  const files = scene.files;
  const queries = scene.document.queries;
  const [query, setQuery] = useState("0");
  const chosen = queries[Number(query)];
  const withWaypoint = (at: "start" | "goal" | "before goal"): Rows | null => {
    const rows = chosen?.waypoints[String(robot)];
    if (chosen === undefined || rows === undefined) return null;
    const next = rows.map((r) => [...r]);
    if (at === "start") next[0] = pose;
    else if (at === "goal") next[next.length - 1] = pose;
    else next.splice(next.length - 1, 0, pose);
    return { ...chosen.waypoints, [String(robot)]: next };
  };
  const roadmapRobot = scene.document.roadmap?.robot;
  return (
    <Stack gap="xs" data-testid="robot-pose">
      <Title order={6}>Robot {robot}: pose</Title>
      <ConfigEditor
        viewer={viewer}
        scene={scene}
        robot={robot}
        value={pose}
        liveCollision={liveCollision}
        onCommit={onPose}
        focused={focused}
      />
      <Group gap="xs">
        {files.map && roadmapRobot === robot && (
          <Act primary onClick={() => void editing.run(addNodes(files.map!, [pose]))}>
            Add a node here
          </Act>
        )}
        {files.query && (
          <Act
            onClick={() =>
              void editing.run(
                putQuery(files.query!, queries.length, { [String(robot)]: [pose, pose] }, true),
              )
            }
          >
            New query from here
          </Act>
        )}
      </Group>
      {files.query && queries.length > 0 && (
        <Group gap="xs" align="end">
          <Select
            size="xs"
            w={90}
            aria-label="query"
            value={query}
            onChange={(v) => v !== null && setQuery(v)}
            data={queries.map((_, q) => ({ value: String(q), label: `query ${q + 1}` }))}
          />
          {(["start", "before goal", "goal"] as const).map((at) => (
            <Act
              key={at}
              onClick={() => {
                const waypoints = withWaypoint(at);
                if (waypoints !== null)
                  void editing.run(putQuery(files.query!, Number(query), waypoints, false));
              }}
            >
              {at === "before goal" ? "add waypoint" : `set ${at}`}
            </Act>
          ))}
        </Group>
      )}
    </Stack>
  );
}

function NodeEditor({ props, row }: { props: EditPanelProps; row: number }) {
  const { viewer, scene, editing, liveCollision } = props;
  const map = scene.files.map!;
  const id = nodeId(scene, row);
  const robot = scene.document.roadmap!.robot;
  return (
    <Stack gap="xs" data-testid="node-editor">
      <Title order={6}>Edit node {id}</Title>
      <ConfigEditor
        viewer={viewer}
        scene={scene}
        robot={robot}
        value={nodeConfig(scene, row)}
        liveCollision={liveCollision}
        onCommit={(config) => void editing.run(moveNode(map, id, config))}
      />
      <Act
        danger
        onClick={() => {
          props.onSelect({ kind: "roadmap" });
          void editing.run(removeNodes(map, [id]));
        }}
      >
        Delete the node
      </Act>
    </Stack>
  );
}

function NodesEditor({ props, rows }: { props: EditPanelProps; rows: number[] }) {
  const { scene, editing } = props;
  const map = scene.files.map!;
  const ids = rows.map((r) => nodeId(scene, r));
  const [keep, ...others] = ids;
  return (
    <Stack gap="xs" data-testid="nodes-editor">
      <Title order={6}>{ids.length} nodes selected</Title>
      <Text size="xs">{ids.join(", ")}</Text>
      <Group gap="xs">
        <Act
          primary
          disabled={ids.length !== 2}
          onClick={() => void editing.run(connectNodes(map, keep!, others[0]!))}
        >
          Connect the two
        </Act>
        <Act
          disabled={ids.length < 2}
          onClick={() => {
            props.onSelect({ kind: "roadmap" });
            void editing.run(mergeNodes(map, keep!, others));
          }}
        >
          Merge into {keep}
        </Act>
        <Act
          danger
          onClick={() => {
            props.onSelect({ kind: "roadmap" });
            void editing.run(removeNodes(map, ids));
          }}
        >
          Delete them
        </Act>
      </Group>
    </Stack>
  );
}

function EdgeEditor({ props, row }: { props: EditPanelProps; row: number }) {
  const { scene, editing } = props;
  const edges = scene.roadmap!.edges;
  const pair: [number, number] = [
    nodeId(scene, edges[2 * row]!),
    nodeId(scene, edges[2 * row + 1]!),
  ];
  return (
    <Act
      danger
      testId="delete-edge"
      onClick={() => {
        props.onSelect({ kind: "roadmap" });
        void editing.run(removeEdges(scene.files.map!, [pair]));
      }}
    >
      Delete edge {pair[0]}–{pair[1]}
    </Act>
  );
}

function PathFrameEditor({ props }: { props: EditPanelProps }) {
  const { viewer, scene, editing, frame, playing, liveCollision } = props;
  const file = scene.files.path!;
  const [loaded, setLoaded] = useState<PathFrame | null>(null);
  const [failed, setFailed] = useState<string | null>(null);
  useEffect(() => {
    if (playing) return;
    setFailed(null);
    const abort = new AbortController();
    getPathFrame(scene.workspace, scene.files, frame, abort.signal).then(
      (f) => !abort.signal.aborted && setLoaded(f),
      (e: unknown) => !abort.signal.aborted && setFailed(errorText(e)),
    );
    return () => abort.abort();
  }, [scene, frame, playing]);
  if (playing) return <Text size="xs">Pause the path to edit its frames.</Text>;
  if (failed)
    return (
      <Text size="xs" c="red">
        {failed}
      </Text>
    );
  if (loaded === null || loaded.frame !== frame) return null;
  if (frame >= loaded.robot_frames)
    return (
      <Text size="xs">
        The robots&apos; frames end at frame {loaded.robot_frames}; after it only the moving
        obstacles&apos; own paths go on.
      </Text>
    );
  const robots = Object.keys(loaded.configs);
  const robot = Number(robots[0]);
  const rows = (config: number[]): Rows =>
    Object.fromEntries(robots.map((r) => [r, [Number(r) === robot ? config : loaded.configs[r]!]]));
  const here = loaded.configs[String(robot)]!;
  return (
    <Stack gap="xs" data-testid="frame-editor">
      <Title order={6}>
        Edit frame {frame + 1} of {loaded.robot_frames}
      </Title>
      <ConfigEditor
        viewer={viewer}
        scene={scene}
        robot={robot}
        value={here}
        liveCollision={liveCollision}
        obstacles={asRows(loaded.obstacles)}
        onCommit={(config) => void editing.run(putFrames(file, frame, rows(config), false))}
      />
      <Group gap="xs">
        <Act onClick={() => void editing.run(putFrames(file, frame + 1, rows(here), true))}>
          Insert a copy after
        </Act>
        <Act
          danger
          disabled={loaded.robot_frames <= 1}
          onClick={() => void editing.run(removeFrames(file, frame, 1))}
        >
          Delete the frame
        </Act>
      </Group>
    </Stack>
  );
}

function QueryEditor({ props, index }: { props: EditPanelProps; index: number }) {
  const { viewer, scene, editing, liveCollision } = props;
  const file = scene.files.query!;
  const query = scene.document.queries[index];
  const [waypoint, setWaypoint] = useState(0);
  if (query === undefined) return null;
  const robots = Object.keys(query.waypoints);
  const robot = robots[0]!;
  const rows = query.waypoints[robot]!;
  const at = Math.min(waypoint, rows.length - 1);
  const replaced = (next: number[][]): Rows => ({ ...query.waypoints, [robot]: next });
  return (
    <Stack gap="xs" data-testid="query-editor">
      <Title order={6}>Edit query {index + 1}</Title>
      <SegmentedControl
        size="xs"
        value={String(at)}
        onChange={(v) => setWaypoint(Number(v))}
        data={rows.map((_, k) => ({
          value: String(k),
          label: waypointLabel(k, rows.length, index, scene.document.queries.length),
        }))}
      />
      <ConfigEditor
        viewer={viewer}
        scene={scene}
        robot={Number(robot)}
        value={rows[at]!}
        liveCollision={liveCollision}
        onCommit={(config) =>
          void editing.run(
            putQuery(file, index, replaced(rows.map((r, k) => (k === at ? config : r))), false),
          )
        }
      />
      <Group gap="xs">
        <Act
          onClick={() => {
            const next = [...rows];
            next.splice(at + 1, 0, rows[at]!);
            void editing.run(putQuery(file, index, replaced(next), false));
            setWaypoint(at + 1);
          }}
        >
          Add a waypoint after
        </Act>
        <Act
          disabled={rows.length <= 2}
          onClick={() =>
            void editing.run(
              putQuery(file, index, replaced(rows.filter((_, k) => k !== at)), false),
            )
          }
        >
          Delete the waypoint
        </Act>
        <Act
          danger
          onClick={() => {
            props.onSelect({ kind: "scene" });
            void editing.run(removeQuery(file, index));
          }}
        >
          Delete the query
        </Act>
      </Group>
    </Stack>
  );
}

export function EditPanel(props: EditPanelProps) {
  const { scene, selection } = props;
  const document = scene.document;
  const [poses, setPoses] = useState<Poses>({});
  useEffect(() => setPoses({}), [scene.files.env]);
  const poseOf = (robot: number): number[] =>
    poses[robot] ?? document.multibodies.find((m) => m.robot === robot)?.configuration ?? [];
  const multibodyIndex =
    selection.kind === "multibody"
      ? selection.index
      : selection.kind === "body"
        ? document.bodies[selection.index]?.multibody
        : undefined;
  const multibody = multibodyIndex === undefined ? undefined : document.multibodies[multibodyIndex];
  let content: React.ReactNode = null;
  if (multibody !== undefined && multibody.robot !== null) {
    const robot = multibody.robot;
    const picked = selection.kind === "body" ? document.bodies[selection.index]?.body : undefined;
    const joints = props.editing.environment?.multibodies?.[multibody.index]?.joints ?? [];
    content = (
      <RobotPose
        props={props}
        robot={robot}
        pose={poseOf(robot)}
        onPose={(pose) => setPoses((p) => ({ ...p, [robot]: pose }))}
        focused={picked === undefined ? [] : jointDofsOf(joints, multibody.dofs, picked)}
      />
    );
  } else if (multibody !== undefined) {
    content = (
      <ObstacleEditor
        viewer={props.viewer}
        scene={scene}
        editing={props.editing}
        index={multibody.index}
        liveCollision={props.liveCollision}
        onPathValidity={props.onPathValidity}
        paths={props.paths}
        frame={props.frame}
        playing={props.playing}
      />
    );
  } else if (selection.kind === "node" && scene.roadmapConfigs !== null) {
    content = <NodeEditor key={selection.row} props={props} row={selection.row} />;
  } else if (selection.kind === "nodes" && scene.roadmapConfigs !== null) {
    content = <NodesEditor props={props} rows={selection.rows} />;
  } else if (selection.kind === "edge" && scene.roadmapConfigs !== null) {
    content = <EdgeEditor props={props} row={selection.row} />;
  } else if (selection.kind === "component" && scene.files.map) {
    const map = scene.files.map;
    content = (
      <Act onClick={() => props.onSaveAs({ path: map, components: [selection.index] })}>
        Save component {selection.index} as a new map…
      </Act>
    );
  } else if (selection.kind === "path" && scene.files.path && !document.path?.link_poses) {
    content = <PathFrameEditor props={props} />;
  } else if (selection.kind === "query" && scene.files.query) {
    content = <QueryEditor key={selection.index} props={props} index={selection.index} />;
  } else if (selection.kind === "scene") {
    content = (
      <EnvironmentEditor
        viewer={props.viewer}
        scene={scene}
        editing={props.editing}
        paths={props.paths}
        onBuildRobot={props.onBuildRobot}
      />
    );
  }
  if (content === null) return null;
  return (
    <Stack gap="xs" mt="sm" data-testid="edit-panel">
      <Divider label="Edit" labelPosition="left" />
      {content}
    </Stack>
  );
}
