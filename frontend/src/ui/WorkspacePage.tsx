/** One workspace: the scene in the centre, the object tree on the left, properties on the
 * right, the toolbar above and the timeline below. */
import { Alert, Anchor, Group, Loader, Text } from "@mantine/core";
import { useCallback, useEffect, useMemo, useRef, useState } from "react";
import type {
  AppliedEdit,
  EventPayload,
  FileRevision,
  HelloMessage,
  Workspace,
} from "@vizmo/shared-schema";
import type { RoadmapValidityBuffer } from "../api/buffers";
import { errorText } from "../api/http";
import {
  getPathValidity,
  getRoadmapValidity,
  getWorkspace,
  listFiles,
  getScene,
  loadBuffers,
  type LoadedScene,
  type Opened,
  type PathValidity,
} from "../api/workspace";
import { rgbToHex } from "../scene/colors";
import type { CSpacePlot } from "../scene/cspace-plot";
import { sampleRows } from "../scene/nodeRobots";
import { visibleNodeIndex } from "../scene/roadmap";
import { installTestHook, type TestReport } from "../scene/testHook";
import type { Pick, ViewStats } from "../scene/viewer";
import { CSpaceDialog } from "./CSpaceDialog";
import { defaultOptions } from "./defaults";
import { row } from "./format";
import { Hud } from "./Hud";
import { MovieDialog } from "./MovieDialog";
import { navigate } from "./navigation";
import { ObjectTree } from "./ObjectTree";
import { OpenDialog } from "./OpenDialog";
import { PropertiesPanel } from "./PropertiesPanel";
import { robotPoses } from "../api/poses";
import { watchWorkspace, type WorkspaceWatch } from "../api/socket";
import { jobEventHub, type JobView } from "../api/jobs";
import { addMultibody } from "../edit/commands";
import { rowValidity } from "../edit/marks";
import { ContextMenu, type ContextAt } from "./edit/ContextMenu";
import { EditPanel } from "./edit/EditPanel";
import { EditToolbar, type EditDialog } from "./edit/EditToolbar";
import { HistoryPanel } from "./edit/HistoryPanel";
import { presentList, selectionWords } from "./edit/presence";
import { ConflictDialog, SaveAsDialog, type SaveAsTarget } from "./edit/SaveControls";
import { meshFiles } from "./edit/EnvironmentEditor";
import { useEditing } from "./edit/useEditing";
import { PlannerDialog } from "./PlannerDialog";
import { RobotBuilderDialog } from "./RobotBuilderDialog";
import { TextEditorDialog } from "./TextEditor/TextEditorDialog";
import { growingScene } from "./growingScene";
import { remapSelection } from "./remapSelection";
import { queryMarkers } from "../api/queryMarkers";
import { ScreenshotDialog } from "./ScreenshotDialog";
import { Timeline } from "./Timeline";
import { Toolbar, type Dialog } from "./Toolbar";
import { UploadDialog } from "./UploadDialog";
import { useViewer } from "./useViewer";
import type { TreeSelection, ViewOptions } from "./viewState";

export function WorkspacePage({ id, opened, me }: { id: string; opened: Opened; me: string }) {
  const [ref, viewer] = useViewer();
  const [workspace, setWorkspace] = useState<Workspace | null>(null);
  const [files, setFiles] = useState<FileRevision[]>([]);
  const [scene, setScene] = useState<LoadedScene | null>(null);
  const [loading, setLoading] = useState(false);
  const [error, setError] = useState<string | null>(null);
  const [options, setOptions] = useState<ViewOptions>(defaultOptions(0));
  const [selection, setSelection] = useState<TreeSelection>({ kind: "scene" });
  const [dialog, setDialog] = useState<Dialog | null>(null);
  const [pathValidity, setPathValidity] = useState<PathValidity | null>(null);
  const [roadmapValidity, setRoadmapValidity] = useState<RoadmapValidityBuffer | null>(null);
  const [checking, setChecking] = useState(false);
  const [frame, setFrame] = useState(0);
  const [playing, setPlaying] = useState(false);
  /** Frames of what plays: the path's, or an edge's while the robot is shown along one. */
  const [frameCount, setFrameCount] = useState(0);
  /** Bumped when a file of the open scene changes, to load it again. */
  const [version, setVersion] = useState(0);
  const plot = useRef<CSpacePlot | null>(null);
  const [editDialog, setEditDialog] = useState<EditDialog | null>(null);
  const [saveAs, setSaveAs] = useState<SaveAsTarget | null>(null);
  const [boxSelect, setBoxSelect] = useState(false);
  const [contextAt, setContextAt] = useState<ContextAt | null>(null);
  const [liveCollision, setLiveCollision] = useState(true);
  const [users, setUsers] = useState<HelloMessage["users"]>([]);
  const [selections, setSelections] = useState<Map<string, string | null>>(new Map());
  const socket = useRef<WorkspaceWatch | null>(null);
  const jobs = useMemo(jobEventHub, []);
  const canEdit = workspace?.role === "owner" || workspace?.role === "editor";
  const editing = useEditing(id, scene, canEdit, setError);
  const report = useRef<
    Omit<
      TestReport,
      keyof ViewStats | "nodesOnScreen" | "bodyPositions" | "gizmoAt" | "gizmoDirections" | "cspace"
    >
  >({
    bufferBytes: 0,
    timings: {},
    movie: null,
    error: null,
  });
  const change = useCallback(
    (patch: Partial<ViewOptions>) => setOptions((o) => ({ ...o, ...patch })),
    [],
  );

  useEffect(() => {
    getWorkspace(id).then(setWorkspace, (e: unknown) => setError(errorText(e)));
    listFiles(id).then(setFiles, (e: unknown) => setError(errorText(e)));
  }, [id]);

  const openedKey = JSON.stringify(opened);
  /** The files the view shows now: a reload of the same files keeps the user's view. */
  const shownKey = useRef<string | null>(null);
  useEffect(() => {
    if (viewer === null) return;
    const abort = new AbortController();
    const live = () => !abort.signal.aborted;
    const again = shownKey.current === openedKey;
    const timings: Record<string, number> = { requested: performance.now() };
    report.current.error = null;
    report.current.timings = timings;
    setLoading(true);
    setError(null);
    const load = async () => {
      const source = await getScene(id, opened, abort.signal);
      timings["document"] = performance.now();
      const loaded = await loadBuffers(id, source, abort.signal);
      if (!live()) return;
      timings["fetched"] = performance.now();
      if (!again) {
        const fresh = defaultOptions(loaded.roadmap?.nodeCount ?? 0);
        setOptions(fresh);
        setSelection({ kind: "scene" });
        viewer.setRoadmapStyle({ nodeShape: fresh.nodeShape, nodeSize: fresh.nodeSize });
      } else {
        const before = current.current;
        setSelection((s) => remapSelection(s, before, loaded));
      }
      setPathValidity(null);
      setRoadmapValidity(null);
      viewer.load(loaded, { keepCamera: again });
      shownKey.current = openedKey;
      timings["built"] = performance.now();
      setScene(loaded);
      report.current.bufferBytes = loaded.bytes;
      const doc = loaded.document;
      if (doc.queries.length > 0) {
        const markers = await queryMarkers(id, loaded.files.env, doc);
        if (live()) viewer.setQueryMarkers(markers);
      }
      if (doc.path !== null && !doc.path.link_poses) {
        const validity = await getPathValidity(id, loaded.files, abort.signal);
        if (!live()) return;
        setPathValidity(validity);
        viewer.setPathValidity(validity);
      }
    };
    load()
      .catch((e: unknown) => {
        if (!live()) return;
        setError(errorText(e));
        report.current.error = errorText(e);
      })
      .finally(() => live() && setLoading(false));
    return () => abort.abort();
  }, [viewer, id, openedKey, version]);

  // Push the options to the viewer.
  useEffect(() => {
    if (viewer === null) return;
    viewer.setLayerVisible("bodies", options.showBodies);
    viewer.setLayerVisible("roadmap", options.showRoadmap);
    viewer.setLayerVisible("path", options.showPath);
    viewer.setQueriesVisible(options.showQueries);
    viewer.setRoadmapStyle({
      nodeShape: options.nodeShape,
      nodeSize: options.nodeSize,
      showNodes: options.showNodes,
      showEdges: options.showEdges,
      visibleComponents: options.visibleComponents,
    });
    viewer.setBackground(options.background);
    viewer.setHelpers({ grid: options.grid, axes: options.axes, bounds: options.bounds });
    viewer.setBodyColoring(options.bodyColoring);
  }, [viewer, scene, options]);

  const [palette, setPalette] = useState<Float32Array>(new Float32Array(0));
  useEffect(() => {
    if (viewer === null) return;
    viewer.setComponentColoring(options.coloring, options.componentColors);
    setPalette(viewer.componentColors());
  }, [viewer, scene, options.coloring, options.componentColors]);

  useEffect(() => {
    viewer?.setGhosts({
      show: options.showPath,
      every: options.ghostEvery,
      from: options.ghostFrom,
      to: options.ghostTo,
    });
  }, [viewer, scene, options.showPath, options.ghostEvery, options.ghostFrom, options.ghostTo]);

  useEffect(() => {
    viewer?.setQueryColors(
      {
        start: rgbToHex(options.startColor),
        waypoint: rgbToHex(options.waypointColor),
        goal: rgbToHex(options.goalColor),
      },
      options.showQueryLabels,
    );
  }, [
    viewer,
    scene,
    options.startColor,
    options.waypointColor,
    options.goalColor,
    options.showQueryLabels,
  ]);

  useEffect(() => {
    if (viewer === null) return;
    viewer.onFrame = (f, state, count) => {
      setFrameCount(count);
      setFrame(f);
      setPlaying(state.playing);
    };
    viewer.onContextMenu = (pick, x, y) => setContextAt({ pick, x, y });
    viewer.onPick = (pick: Pick, adding: boolean) => {
      if (adding && pick?.kind === "node") setSelection((s) => withNode(s, pick.row));
      else if (adding) return;
      else if (pick === null) setSelection({ kind: "scene" });
      else if (pick.kind === "node") setSelection({ kind: "node", row: pick.row });
      else if (pick.kind === "edge") setSelection({ kind: "edge", row: pick.row });
      else setSelection({ kind: "body", index: pick.index });
    };
    return installTestHook((query) => ({
      ...viewer.stats(),
      ...report.current,
      nodesOnScreen: viewer.nodesOnScreen(query.nodes ?? []),
      bodyPositions: viewer.bodyPositions(query.bodies ?? []),
      gizmoAt: viewer.gizmoOnScreen(),
      gizmoDirections: viewer.gizmoDirections(),
      cspace: plot.current && {
        ...plot.current.stats,
        nodesOnPlot: (query.nodes ?? []).map((row) => plot.current!.screenOf(row)),
      },
    }));
  }, [viewer]);

  // Nodes drawn as robots: the robot posed at a sample of the nodes shown.
  useEffect(() => {
    if (viewer === null || scene?.roadmap == null || scene.roadmapConfigs === null) return;
    if (options.nodeShape !== "robots") {
      viewer.setNodeRobots(null);
      return;
    }
    let live = true;
    const { configs, dofs } = scene.roadmapConfigs;
    const rows = sampleRows(visibleNodeIndex(scene.roadmap.components, options.visibleComponents));
    const values = rows.map((r) => Array.from(row(configs, dofs, r)));
    const robot = scene.document.roadmap!.robot;
    robotPoses(id, scene.files.env, scene.document, robot, values).then(
      (bodies) => live && viewer.setNodeRobots({ rows, bodies }),
      (e: unknown) => live && setError(errorText(e)),
    );
    return () => {
      live = false;
    };
  }, [viewer, id, scene, options.nodeShape, options.visibleComponents]);

  // A node or edge selected in the tree, the plot or the view is selected in all three.
  useEffect(() => {
    if (viewer === null || scene?.roadmap == null) return;
    if (selection.kind === "node") viewer.select({ kind: "node", row: selection.row });
    else if (selection.kind === "nodes") viewer.select(null, selection.rows);
    else if (selection.kind === "edge") {
      const e = scene.roadmap.edges;
      viewer.select({
        kind: "edge",
        row: selection.row,
        from: e[2 * selection.row]!,
        to: e[2 * selection.row + 1]!,
      });
    } else viewer.select(null);
  }, [viewer, scene, selection]);

  // The scene a check was asked for: its answers are dropped if another opened meanwhile.
  const current = useRef<LoadedScene | null>(null);
  current.current = scene;
  const checkCollisions = useCallback(async () => {
    if (viewer === null || scene === null) return;
    const still = () => current.current === scene;
    setChecking(true);
    try {
      if (scene.roadmap !== null) {
        const validity = await getRoadmapValidity(id, scene.files);
        if (!still()) return;
        setRoadmapValidity(validity);
        viewer.setRoadmapValidity(validity);
      }
      if (scene.document.path !== null && !scene.document.path.link_poses) {
        const validity = await getPathValidity(id, scene.files);
        if (!still()) return;
        setPathValidity(validity);
        viewer.setPathValidity(validity);
      }
    } catch (e) {
      setError(errorText(e));
    } finally {
      setChecking(false);
    }
  }, [id, scene, viewer]);

  // Files saved by others (or by a planner job) show up: the list at once, the scene when one
  // of its own files changed.
  const shown = useRef<string[]>([]);
  shown.current = scene
    ? [scene.files.env, scene.files.map, scene.files.path, scene.files.query].filter(
        (f): f is string => !!f,
      )
    : [];
  const saidNow = useRef<string | null>(null);
  const onEvent = useRef(editing.onEvent);
  onEvent.current = editing.onEvent;
  useEffect(() => {
    const watch = watchWorkspace(
      id,
      (event) => {
        jobs.emit(event.kind, event.payload);
        onEvent.current(event);
        if (event.kind === "presence") {
          setUsers((event.payload as EventPayload<"presence">).users);
        } else if (event.kind === "selection" && event.actor !== null) {
          const said = (event.payload as EventPayload<"selection">).selection;
          const text = typeof said["text"] === "string" ? said["text"] : null;
          setSelections((old) => new Map(old).set(event.actor!, text));
        } else if (event.kind === "files_changed") {
          void listFiles(id).then(setFiles, () => undefined);
          const changed = (event.payload as EventPayload<"files_changed">).files;
          if (changed.some((f) => shown.current.includes(f.path))) setVersion((v) => v + 1);
        } else if (event.kind === "scene_edit" || event.kind === "draft_discarded") {
          const file =
            event.kind === "scene_edit"
              ? (event.payload as unknown as AppliedEdit).file
              : (event.payload as EventPayload<"draft_discarded">).path;
          if (shown.current.includes(file)) setVersion((v) => v + 1);
        }
      },
      (hello) => {
        setUsers(hello.users);
        // A new connection: say again what this user has selected.
        watch.send({ type: "select", selection: { text: saidNow.current } });
      },
    );
    socket.current = watch;
    return () => {
      socket.current = null;
      watch.close();
    };
  }, [id, jobs]);

  // Tell the others what this user has selected.
  const said = selectionWords(selection, scene);
  saidNow.current = said;
  useEffect(() => {
    socket.current?.send({ type: "select", selection: { text: said } });
  }, [said]);

  // Box selection: a drag selects the nodes inside (with Shift, adds them).
  useEffect(() => {
    if (viewer === null) return;
    viewer.setBoxSelect(
      boxSelect
        ? (rows, adding) =>
            setSelection((s) =>
              rows.reduce((acc, row) => withNode(acc, row), adding ? s : { kind: "scene" }),
            )
        : null,
    );
  }, [viewer, boxSelect]);

  // Nodes that edits put in collision are marked, until a whole check replaces the marks.
  const marks = scene?.files.map ? editing.invalidNodes.get(scene.files.map) : undefined;
  useEffect(() => {
    if (viewer === null || scene?.roadmap == null || scene.roadmapConfigs === null) return;
    if (roadmapValidity !== null || marks === undefined) return;
    viewer.setRoadmapValidity({
      nodeCount: scene.roadmap.nodeCount,
      edgeCount: scene.roadmap.edgeCount,
      nodeValid: rowValidity(scene.roadmapConfigs.ids, marks),
      edgeValid: new Uint8Array(scene.roadmap.edgeCount).fill(1),
    });
  }, [viewer, scene, marks, roadmapValidity]);

  // A running job's roadmap drawn as it grows (over the scene's own).
  const showJob = useCallback(
    (job: JobView) => {
      if (viewer === null || scene === null) return;
      job.roadmap().then(
        (roadmap) => roadmap && viewer.load(growingScene(scene, roadmap), { keepCamera: true }),
        () => undefined,
      );
    },
    [viewer, scene],
  );

  const onPathValidity = useCallback(
    (validity: PathValidity | null) => {
      setPathValidity(validity);
      viewer?.setPathValidity(validity);
    },
    [viewer],
  );

  const reloadFiles = useCallback(
    () => listFiles(id).then(setFiles, (e: unknown) => setError(errorText(e))),
    [id],
  );
  const paths = useMemo(() => files.filter((f) => !f.deleted).map((f) => f.path), [files]);

  return (
    <div className="vizmo-layout" data-testid="workspace">
      <header style={{ gridArea: "top" }}>
        <Group gap="xs" px="xs" py={4} wrap="nowrap">
          <Anchor
            href="/workspaces"
            size="sm"
            onClick={(e) => {
              e.preventDefault();
              navigate({ page: "workspaces" });
            }}
          >
            Workspaces
          </Anchor>
          <Text size="sm" fw={600} truncate>
            {workspace?.name ?? ""}
          </Text>
          <Toolbar
            viewer={viewer}
            scene={scene}
            options={options}
            onChange={change}
            onDialog={setDialog}
            onCheck={checkCollisions}
            checking={checking}
          />
          {loading && <Loader size="xs" />}
        </Group>
        <EditToolbar
          editing={editing}
          states={scene?.states ?? []}
          boxSelect={boxSelect}
          onBoxSelect={setBoxSelect}
          liveCollision={liveCollision}
          onLiveCollision={setLiveCollision}
          onDialog={setEditDialog}
          onSaveAs={setSaveAs}
          present={presentList(users, selections)}
          me={me}
        />
      </header>
      <nav style={{ gridArea: "tree" }} className="vizmo-panel">
        <ObjectTree
          scene={scene}
          options={options}
          onChange={change}
          selection={selection}
          onSelect={setSelection}
          palette={palette}
        />
      </nav>
      <main style={{ gridArea: "view" }} className="vizmo-view" ref={ref}>
        {options.showHud && scene && <Hud scene={scene} selection={selection} frame={frame} />}
        {viewer !== null && scene !== null && (
          <ContextMenu
            at={contextAt}
            onClose={() => setContextAt(null)}
            viewer={viewer}
            scene={scene}
            editing={editing}
            selection={selection}
            onSelect={setSelection}
          />
        )}
        {error && (
          <Alert
            color="red"
            className="vizmo-error"
            role="alert"
            withCloseButton
            onClose={() => setError(null)}
          >
            {error}
          </Alert>
        )}
      </main>
      <aside style={{ gridArea: "props" }} className="vizmo-panel">
        <PropertiesPanel
          viewer={viewer}
          workspace={id}
          scene={scene}
          options={options}
          onChange={change}
          selection={selection}
          onSelect={setSelection}
          roadmapValidity={roadmapValidity}
          palette={palette}
        />
        {canEdit && viewer !== null && scene !== null && (
          <EditPanel
            viewer={viewer}
            scene={scene}
            editing={editing}
            selection={selection}
            onSelect={setSelection}
            frame={frame}
            playing={playing}
            liveCollision={liveCollision}
            paths={paths}
            onPathValidity={onPathValidity}
            onBuildRobot={() => setEditDialog("robot")}
            onSaveAs={setSaveAs}
          />
        )}
      </aside>
      <footer style={{ gridArea: "time" }}>
        <Timeline
          viewer={viewer}
          frames={frameCount}
          frame={frame}
          playing={playing}
          validity={pathValidity}
        />
      </footer>
      <OpenDialog
        opened={dialog === "open"}
        onClose={() => setDialog(null)}
        paths={paths}
        current={scene?.files ?? null}
        onOpen={(chosen) => navigate({ page: "workspace", id, opened: chosen })}
      />
      <UploadDialog
        opened={dialog === "upload"}
        onClose={() => setDialog(null)}
        workspace={id}
        onUploaded={reloadFiles}
      />
      <ScreenshotDialog
        opened={dialog === "screenshot"}
        onClose={() => setDialog(null)}
        viewer={viewer}
      />
      <MovieDialog
        opened={dialog === "movie"}
        onClose={() => setDialog(null)}
        viewer={viewer}
        frames={frameCount}
        name={scene?.files.path ?? "movie"}
        onRecorded={(movie) => (report.current.movie = movie)}
      />
      <CSpaceDialog
        opened={dialog === "cspace"}
        onClose={() => setDialog(null)}
        scene={scene}
        palette={palette}
        options={options}
        selection={selection}
        onSelect={setSelection}
        plot={plot}
      />
      <HistoryPanel
        editing={editing}
        opened={editDialog === "history"}
        onClose={() => setEditDialog(null)}
      />
      <SaveAsDialog
        editing={editing}
        target={saveAs}
        taken={paths}
        onClose={() => setSaveAs(null)}
      />
      <ConflictDialog editing={editing} onSaveAs={setSaveAs} />
      <TextEditorDialog
        key={id}
        opened={editDialog === "text"}
        onClose={() => setEditDialog(null)}
        workspaceId={id}
        files={files}
        initialPath={scene?.files.env ?? null}
        env={scene?.files.env ?? null}
      />
      {scene !== null && canEdit && (
        <PlannerDialog
          opened={editDialog === "planner"}
          onClose={() => setEditDialog(null)}
          workspace={id}
          env={scene.files.env}
          query={scene.files.query ?? null}
          events={jobs.events}
          onRoadmap={showJob}
          onFinished={(made) => {
            const map = made.find((f) => f.path.endsWith(".map"))?.path;
            const path = made.find((f) => f.path.endsWith(".path"))?.path;
            if (map === undefined && path === undefined) setVersion((v) => v + 1);
            else navigate({ page: "workspace", id, opened: { ...scene.files, map, path } });
          }}
        />
      )}
      {scene !== null && canEdit && (
        <RobotBuilderDialog
          opened={editDialog === "robot"}
          onClose={() => setEditDialog(null)}
          workspace={id}
          envPath={scene.files.env}
          meshes={meshFiles(paths)}
          onBuilt={async (multibody) => {
            if (editing.environment === null) throw new Error("the environment is still loading");
            const applied = await editing.run(
              addMultibody(editing.environment, scene.files.env, multibody, "build a robot"),
            );
            if (applied === null) throw new Error("the environment did not take the robot");
            setEditDialog(null);
          }}
        />
      )}
    </div>
  );
}

/** The selection with one more node (a node or nodes selected: several nodes). */
function withNode(selection: TreeSelection, row: number): TreeSelection {
  const rows =
    selection.kind === "node" ? [selection.row] : selection.kind === "nodes" ? selection.rows : [];
  if (rows.includes(row)) return rows.length === 1 ? selection : { kind: "nodes", rows };
  const next = [...rows, row];
  return next.length === 1 ? { kind: "node", row } : { kind: "nodes", rows: next };
}
