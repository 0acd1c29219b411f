/**
 * The three.js view: the one object the UI (and the render-only page) talks to. It owns the
 * renderer, the scene graph and its layers (bodies, roadmap, path ghosts, queries, helpers),
 * the camera and playback; the UI sets what to show through these typed methods and hears
 * back through the callbacks. Frames are drawn on demand (and every animation frame while
 * playing), so an idle view costs nothing.
 */
import * as THREE from "three";
import { CSS2DRenderer } from "three/addons/renderers/CSS2DRenderer.js";
import type { SceneDocument } from "@vizmo/shared-schema";
import type { PathFramesBuffer, RoadmapValidityBuffer } from "../api/buffers";
import type { LoadedScene, PathValidity } from "../api/workspace";
import { BodiesLayer, type BodyColoring, type RenderMode } from "./bodies";
import { CameraRig, type CameraState, type PresetView } from "./camera";
import { Gizmo, type GizmoMode } from "./gizmo";
import {
  pixelsToPng,
  renderToPixels,
  viewOffset,
  type CaptureOptions,
  type Region,
} from "./capture";
import {
  BACKGROUND_COLOR,
  componentPalette,
  DEFAULT_COLORING,
  GOAL_COLOR,
  INVALID_COLOR,
  nodeColors,
  PATH_COLOR,
  rgbToHex,
  SELECTION_COLOR,
  srgbToLinear,
  START_COLOR,
  WAYPOINT_COLOR,
  type ComponentColoring,
  type RGB,
} from "./colors";
import { NodeRobots, type NodeRobotPoses } from "./nodeRobots";
import { PathLayer, type GhostStyle } from "./path";
import { nearestEdge, nearestNode, nodesInRect, projectToScreen } from "./picking";
import { Player, type PlayerState } from "./player";
import { QueriesLayer, type QueryColors, type WaypointMarker } from "./queries";
import { RoadmapLayer, type RoadmapStyle } from "./roadmap";
import { warmUp } from "./warmup";

export type BoundsMode = "file" | "computed" | "hidden";

export type Pick =
  | { kind: "node"; row: number }
  | { kind: "edge"; row: number; from: number; to: number }
  | { kind: "body"; index: number }
  | null;

/** What the test hook reports: counts of what is drawn now. */
export interface ViewStats {
  ready: boolean;
  bodies: number;
  visibleBodies: number;
  roadmapNodes: number;
  roadmapEdges: number;
  drawnNodes: number;
  drawnEdges: number;
  /** Of the drawn edges, those drawn through their intermediate configurations. */
  curvedEdges: number;
  components: number;
  pathFrames: number;
  frame: number;
  playing: boolean;
  ghosts: number;
  colliding: number;
  collidingFrames: number;
  invalidNodes: number;
  invalidEdges: number;
  queryMarkers: number;
  labels: number;
  /** Nodes drawn as the robot standing at them. */
  nodeRobots: number;
  drawCalls: number;
  /** Shader programs compiled so far. */
  programs: number;
  frameTimes: number[];
  /** Milliseconds from navigation start to the first frame of the loaded scene. */
  firstFrameMs: number | null;
  /** What is selected in the view. */
  selection: Pick;
  /** The first components' colors as drawn, "#rrggbb". */
  componentColors: string[];
  /** Is the transform gizmo on something? */
  gizmo: boolean;
}

const PICK_RADIUS = 8;
const FRAME_TIMES_KEPT = 240;

export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly rig: CameraRig;
  readonly player = new Player();
  readonly bodies = new BodiesLayer();
  readonly roadmap: RoadmapLayer;
  readonly path = new PathLayer();
  readonly queries = new QueriesLayer();
  readonly nodeRobots = new NodeRobots();
  private nodeRobotPoses: NodeRobotPoses | null = null;
  private labels = new CSS2DRenderer();
  private helpers = new THREE.Group();
  private document: SceneDocument | null = null;
  private pathValidity: PathValidity | null = null;
  /** The scene's own path, kept while other frames (an edge's) play instead. */
  private scenePath: PathFramesBuffer | null = null;
  private playingOther = false;
  private coloring: ComponentColoring = DEFAULT_COLORING;
  private overrides = new Map<number, RGB>();
  private palette: Float32Array = new Float32Array(0);
  private ghostStyle: GhostStyle = {
    show: true,
    every: 10,
    from: [0.2, 0.6, 1],
    to: [1, 0.4, 0.2],
  };
  private queryColors: QueryColors = {
    start: rgbToHex(START_COLOR),
    waypoint: rgbToHex(WAYPOINT_COLOR),
    goal: rgbToHex(GOAL_COLOR),
  };
  private showQueryLabels = true;
  private show = { grid: true, axes: false, bounds: "file" as BoundsMode };
  private mountedBody = -1;
  private needsRender = true;
  private last = performance.now();
  private frameTimes: number[] = [];
  private running = true;
  private resizeObserver: ResizeObserver;
  private pointerDown: { x: number; y: number } | null = null;
  private ready = false;
  private loadedAt: number | null = null;
  /** When the first frame after the last load was drawn (ms since navigation start). */
  private firstFrameAt: number | null = null;
  /** Frees the warm-up materials (after the first frame of a scene). */
  private dropWarmUp: (() => void) | null = null;
  private selected: Pick = null;
  readonly gizmo: Gizmo;
  /** Bodies drawn where an edit puts them (a configuration being edited), over the frame's. */
  private editPoses: ReadonlyMap<number, ArrayLike<number>> | null = null;
  private editBounds: THREE.Box3 | null = null;
  /** Bodies in collision where an edit puts them, shown instead of the path's. */
  private editColliding: ReadonlySet<number> | null = null;

  /** A right click (without a drag) on the view: what is there, and where (CSS pixels). */
  onContextMenu: ((pick: Pick, x: number, y: number) => void) | null = null;
  /** A click picked something (`adding`: with Shift, to add it to the selection). */
  onPick: ((pick: Pick, adding: boolean) => void) | null = null;
  /** Called with the frame shown, the player's state and how many frames it plays. */
  onFrame: ((frame: number, state: PlayerState, frameCount: number) => void) | null = null;
  /** Whether the view is drawn on screen as it changes; a page that only captures pictures
   * offscreen (the server's renderer) turns it off and saves drawing each frame twice. */
  drawsOnScreen = true;

  constructor(readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    // Asking for a shader's log waits for its compilation: seconds on a software GL. Only the
    // development build checks the shaders (ours are three.js's own).
    this.renderer.debug.checkShaderErrors = import.meta.env.DEV;
    this.renderer.setClearColor(
      new THREE.Color().setRGB(...BACKGROUND_COLOR, THREE.SRGBColorSpace),
    );
    const canvas = this.renderer.domElement;
    canvas.style.display = "block";
    canvas.dataset["vizmo"] = "view";
    container.appendChild(canvas);
    this.labels.domElement.style.position = "absolute";
    this.labels.domElement.style.inset = "0";
    this.labels.domElement.style.pointerEvents = "none";
    container.appendChild(this.labels.domElement);
    this.rig = new CameraRig(canvas, 1);
    this.rig.controls.addEventListener("change", () => this.requestRender());
    this.rig.controls.addEventListener("start", () => this.roadmap.setMoving(true));
    this.rig.controls.addEventListener("end", () => {
      this.roadmap.setMoving(false);
      this.requestRender();
    });
    this.roadmap = new RoadmapLayer({
      path: new THREE.Color().setRGB(...PATH_COLOR, THREE.SRGBColorSpace),
      invalid: new THREE.Color().setRGB(...INVALID_COLOR, THREE.SRGBColorSpace),
      selection: new THREE.Color().setRGB(...SELECTION_COLOR, THREE.SRGBColorSpace),
    });
    this.scene.add(
      this.helpers,
      this.bodies.group,
      this.roadmap.group,
      this.path.group,
      this.queries.group,
    );
    this.roadmap.group.add(this.nodeRobots.group);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(0.5, -0.8, 1);
    this.scene.add(sun);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.gizmo = new Gizmo(this.rig.camera, canvas, this.scene);
    this.gizmo.controls.addEventListener("change", () => this.requestRender());
    this.gizmo.controls.addEventListener("dragging-changed", (event) => {
      this.rig.controls.enabled = !event.value && this.boxSelect === null;
    });
    canvas.addEventListener(
      "pointerdown",
      (e) => (this.pointerDown = { x: e.clientX, y: e.clientY }),
    );
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    canvas.addEventListener("pointermove", (e) => this.dragBox(e, "move"));
    canvas.addEventListener("pointerup", (e) => {
      this.dragBox(e, "up");
      this.clicked(e);
    });
    this.resize();
    this.dropWarmUp = warmUp(this.renderer, this.scene, this.rig.camera);
    requestAnimationFrame(this.loop);
  }

  // -- loading -----------------------------------------------------------------------------

  /** Shows a scene; `keepCamera` keeps the camera where it is and playback where it was (the
   * same files again). */
  load(scene: LoadedScene, { keepCamera = false }: { keepCamera?: boolean } = {}): void {
    this.document = scene.document;
    this.pathValidity = null;
    this.overrides.clear();
    this.gizmo.detach();
    this.editPoses = null;
    this.editColliding = null;
    this.editBounds = null;
    this.bodies.load(scene.document, scene.meshes);
    this.scenePath = scene.path;
    this.playingOther = false;
    this.path.load(scene.path);
    // The same files again (after an edit, say): playback goes on where it was.
    const playing = keepCamera && this.player.frameCount === this.path.frameCount;
    this.player.frameCount = this.path.frameCount;
    if (!playing) this.player.first();
    const roadmap = scene.roadmap;
    this.palette = componentPalette(
      scene.document.roadmap?.components ?? 0,
      this.coloring,
      this.overrides,
    );
    this.roadmap.load(
      roadmap,
      roadmap === null ? null : srgbToLinear(nodeColors(roadmap.components, this.palette)),
      {
        nodes: scene.document.roadmap?.path_nodes ?? [],
        edges: scene.document.roadmap?.path_edges ?? [],
      },
      scene.intermediates,
      this.sceneBox().getSize(new THREE.Vector3()).length() / 150,
    );
    this.queries.clear();
    this.nodeRobotPoses = null;
    this.nodeRobots.clear();
    this.mountCamera(-1);
    this.rebuildGhosts();
    this.rebuildHelpers();
    if (!keepCamera) this.rig.setBounds(this.sceneBox());
    this.showFrame();
    this.ready = true;
    this.loadedAt = performance.now();
    this.firstFrameAt = null;
    this.requestRender();
  }

  setQueryMarkers(markers: WaypointMarker[]): void {
    this.queries.load(markers, this.document?.queries.length ?? 0);
    this.redrawQueries();
  }

  setPathValidity(validity: PathValidity | null): void {
    this.pathValidity = validity;
    this.showFrame();
  }

  setRoadmapValidity(validity: RoadmapValidityBuffer | null): void {
    this.roadmap.setValidity(validity);
    this.requestRender();
  }

  // -- bodies ------------------------------------------------------------------------------

  setBodyMode(indices: readonly number[], mode: RenderMode): void {
    this.bodies.setMode(indices, mode);
    this.requestRender();
  }

  setBodyColor(indices: readonly number[], rgb: RGB): void {
    this.bodies.setColor(indices, rgb);
    this.requestRender();
  }

  setBodyColoring(coloring: BodyColoring): void {
    this.bodies.setColoring(coloring);
    this.requestRender();
  }

  // -- roadmap -----------------------------------------------------------------------------

  setRoadmapStyle(style: Partial<RoadmapStyle>): void {
    this.roadmap.setStyle(style);
    this.requestRender();
  }

  setComponentColoring(
    coloring: ComponentColoring,
    overrides: ReadonlyMap<number, RGB> = this.overrides,
  ): void {
    this.coloring = coloring;
    this.overrides = new Map(overrides);
    const data = this.roadmap.data;
    this.palette = componentPalette(
      this.document?.roadmap?.components ?? 0,
      coloring,
      this.overrides,
    );
    if (data !== null)
      this.roadmap.setNodeColors(srgbToLinear(nodeColors(data.components, this.palette)));
    this.redrawNodeRobots();
    this.requestRender();
  }

  /** Draws the robot at these nodes (null: none), in the nodes' component colors. */
  setNodeRobots(poses: NodeRobotPoses | null): void {
    this.nodeRobotPoses = poses;
    this.redrawNodeRobots();
    this.requestRender();
  }

  private redrawNodeRobots(): void {
    const data = this.roadmap.data;
    if (this.nodeRobotPoses === null) return this.nodeRobots.clear();
    const colors = data === null ? null : srgbToLinear(nodeColors(data.components, this.palette));
    this.nodeRobots.set(this.nodeRobotPoses, colors, (body) => this.geometryOf(body));
  }

  private geometryOf(body: number): THREE.BufferGeometry | null {
    return (this.bodies.meshOf(body)?.geometry as THREE.BufferGeometry | undefined) ?? null;
  }

  /** The (components, 3) sRGB palette in use, for the UI and the C-space plot. */
  componentColors(): Float32Array {
    return this.palette;
  }

  /** Highlights what is picked, and with it more nodes (rows) of a selection of several. */
  select(pick: Pick, more: readonly number[] = []): void {
    this.selected = pick;
    const nodes = pick?.kind === "node" ? [pick.row, ...more] : more;
    this.roadmap.setSelection(nodes, pick?.kind === "edge" ? pick.row : -1);
    this.requestRender();
  }

  // -- path and playback -------------------------------------------------------------------

  setGhosts(style: Partial<GhostStyle>): void {
    this.ghostStyle = { ...this.ghostStyle, ...style };
    this.rebuildGhosts();
    this.requestRender();
  }

  private rebuildGhosts(): void {
    this.path.setGhosts(this.ghostStyle, (body) => this.geometryOf(body));
  }

  /** Plays other frames (e.g. the robot along a roadmap edge) in place of the path; null goes
   * back to the scene's path. */
  playFrames(frames: PathFramesBuffer | null): void {
    this.playingOther = frames !== null;
    this.path.load(frames ?? this.scenePath);
    this.player.frameCount = this.path.frameCount;
    this.player.first();
    this.rebuildGhosts();
    if (frames !== null) this.player.play(1);
    this.last = performance.now();
    this.showFrame();
  }

  /** Runs `change` on the player, then shows where it landed. */
  control(change: (player: Player) => void): void {
    change(this.player);
    this.last = performance.now();
    this.showFrame();
  }

  /** Poses the bodies at the player's frame, paints the colliding ones, moves a mounted camera. */
  private showFrame(): void {
    const frames = this.path.frames;
    const frame = this.player.frame;
    if (frames !== null && frames.bodyCount === this.bodies.count) {
      this.bodies.setPoses(frames.poses, this.path.offsetOf(frame));
    }
    if (this.editPoses !== null) this.bodies.setMatrices(this.editPoses);
    const colliding = (!this.playingOther && this.pathValidity?.colliding[frame]) || [];
    this.bodies.setColliding(this.editColliding ?? new Set(colliding));
    if (this.mountedBody >= 0)
      this.rig.follow(this.bodies.matrixOf(this.mountedBody, new THREE.Matrix4()));
    this.onFrame?.(frame, this.player.state, this.player.frameCount);
    this.requestRender();
  }

  // -- queries -----------------------------------------------------------------------------

  setQueryColors(colors: Partial<QueryColors>, showLabels = this.showQueryLabels): void {
    this.queryColors = { ...this.queryColors, ...colors };
    this.showQueryLabels = showLabels;
    this.redrawQueries();
  }

  setQueriesVisible(visible: boolean): void {
    this.queries.group.visible = visible;
    this.requestRender();
  }

  private redrawQueries(): void {
    this.queries.draw(this.queryColors, this.showQueryLabels, (body) => this.geometryOf(body));
    this.requestRender();
  }

  // -- helpers, background, camera ---------------------------------------------------------

  setBackground(rgb: RGB): void {
    this.renderer.setClearColor(new THREE.Color().setRGB(...rgb, THREE.SRGBColorSpace));
    this.requestRender();
  }

  setHelpers(show: Partial<{ grid: boolean; axes: boolean; bounds: BoundsMode }>): void {
    this.show = { ...this.show, ...show };
    this.rebuildHelpers();
    this.requestRender();
  }

  setLayerVisible(layer: "roadmap" | "path" | "queries" | "bodies", visible: boolean): void {
    const group = {
      roadmap: this.roadmap.group,
      path: this.path.group,
      queries: this.queries.group,
      bodies: this.bodies.group,
    }[layer];
    group.visible = visible;
    this.requestRender();
  }

  /** The environment's boundary box, or the box of the bodies when the file gives none. */
  /** Draws the boundary box where an edit puts it (a face being dragged); null: the file's. */
  setEditBounds(box: [number[], number[]] | null): void {
    this.editBounds =
      box === null
        ? null
        : new THREE.Box3(new THREE.Vector3(...box[0]), new THREE.Vector3(...box[1]));
    this.rebuildHelpers();
    this.requestRender();
  }

  private boundaryBox(mode: BoundsMode): THREE.Box3 | null {
    const doc = this.document;
    if (doc === null || mode === "hidden") return null;
    if (this.editBounds !== null && mode === "file") return this.editBounds.clone();
    const computed = new THREE.Box3(
      new THREE.Vector3(...doc.bounds[0]!),
      new THREE.Vector3(...doc.bounds[1]!),
    );
    const boundary = doc.boundary;
    if (mode === "computed" || boundary === null) return computed;
    if (boundary.shape === "box") {
      const [x = [0, 0], y = [0, 0], z] = boundary.ranges;
      const zr = z ?? [computed.min.z, computed.max.z];
      return new THREE.Box3(
        new THREE.Vector3(x[0], y[0], zr[0]),
        new THREE.Vector3(x[1], y[1], zr[1]),
      );
    }
    const [cx = 0, cy = 0, cz = 0] = boundary.center;
    const r = boundary.radius;
    return new THREE.Box3(
      new THREE.Vector3(cx - r, cy - r, cz - r),
      new THREE.Vector3(cx + r, cy + r, cz + r),
    );
  }

  private sceneBox(): THREE.Box3 {
    const box =
      this.boundaryBox("computed") ??
      new THREE.Box3(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
    const boundary = this.boundaryBox("file");
    if (boundary !== null) box.union(boundary);
    if (box.isEmpty() || box.getSize(new THREE.Vector3()).length() === 0) box.expandByScalar(1);
    return box;
  }

  private clearHelpers(): void {
    this.helpers.traverse((o) => {
      const g = o as Partial<THREE.Mesh>;
      g.geometry?.dispose();
      (g.material as THREE.Material | undefined)?.dispose();
    });
    this.helpers.clear();
  }

  private rebuildHelpers(): void {
    this.clearHelpers();
    const box = this.sceneBox();
    const size = box.getSize(new THREE.Vector3());
    const center = box.getCenter(new THREE.Vector3());
    if (this.show.grid) {
      const extent = Math.max(size.x, size.y) * 1.2;
      const grid = new THREE.GridHelper(extent, 20, 0x555a66, 0x33363f);
      grid.rotation.x = Math.PI / 2;
      grid.position.set(center.x, center.y, box.min.z);
      grid.name = "grid";
      this.helpers.add(grid);
    }
    if (this.show.axes) {
      const axes = new THREE.AxesHelper(Math.max(size.length() / 4, 1e-3));
      axes.name = "axes";
      this.helpers.add(axes);
    }
    const bounds = this.boundaryBox(this.show.bounds);
    if (bounds !== null) {
      const helper = new THREE.Box3Helper(bounds, 0x8890a0);
      helper.name = "bounds";
      this.helpers.add(helper);
    }
  }

  camera(): CameraRig {
    return this.rig;
  }

  resetCamera(): void {
    this.mountCamera(-1);
    this.rig.reset();
    this.requestRender();
  }

  fitCamera(): void {
    this.mountCamera(-1);
    this.rig.fit();
    this.requestRender();
  }

  presetView(view: PresetView): void {
    this.mountCamera(-1);
    this.rig.preset(view);
    this.requestRender();
  }

  restoreCamera(state: CameraState): void {
    this.mountCamera(-1);
    this.rig.restore(state);
    this.requestRender();
  }

  /** Mounts the camera on a body (it then follows it while the path plays); -1 unmounts. */
  mountCamera(body: number): void {
    if (body < 0) {
      if (this.rig.mounted) this.rig.unmount();
    } else {
      this.rig.mountOn(this.bodies.matrixOf(body, new THREE.Matrix4()));
    }
    this.mountedBody = body;
    this.requestRender();
  }

  // -- editing -----------------------------------------------------------------------------

  /** Draws bodies at given matrices (16 numbers, column-major) over the frame's poses, e.g.
   * the robot at a configuration being edited; null: as the frame has them. */
  setEditPoses(poses: ReadonlyMap<number, ArrayLike<number>> | null): void {
    this.editPoses = poses;
    this.showFrame();
  }

  /** Marks the bodies in collision where an edit puts things; null: the path's marks. */
  setEditColliding(bodies: readonly number[] | null): void {
    this.editColliding = bodies === null ? null : new Set(bodies);
    this.showFrame();
  }

  /** Puts the gizmo on bodies (or, with an `anchor`, on a point that no body follows: a face of
   * the bounding box); the drag reports the world motion so far (`change`) and, once
   * released, all of it (`commit`). */
  attachGizmo(
    bodies: readonly number[],
    mode: GizmoMode,
    handlers: {
      axes?: { x: boolean; y: boolean; z: boolean };
      /** Where the gizmo stands (default: the first body's pose now). */
      anchor?: THREE.Matrix4;
      change: (delta: THREE.Matrix4) => void;
      commit: (delta: THREE.Matrix4) => void;
    },
  ): void {
    const meshes = bodies
      .map((b) => this.bodies.meshOf(b))
      .filter((m): m is THREE.Mesh => m !== null);
    const anchor =
      handlers.anchor ??
      (meshes.length > 0 ? this.bodies.matrixOf(bodies[0]!, new THREE.Matrix4()) : null);
    if (anchor === null) {
      this.detachGizmo();
      return;
    }
    this.gizmo.attach({ ...handlers, anchor, meshes, mode });
    this.requestRender();
  }

  detachGizmo(): void {
    this.gizmo.detach();
    this.requestRender();
  }

  // -- picking -----------------------------------------------------------------------------

  private clicked(event: PointerEvent): void {
    const down = this.pointerDown;
    this.pointerDown = null;
    // A press that did not move is a pick, on the gizmo too (a drag of it moves things).
    if (down === null || Math.hypot(event.clientX - down.x, event.clientY - down.y) > 4) return;
    const rect = this.renderer.domElement.getBoundingClientRect();
    const [x, y] = [event.clientX - rect.left, event.clientY - rect.top];
    const pick = this.pickAt(x, y);
    if (event.button === 2) {
      this.onContextMenu?.(pick, x, y);
      return;
    }
    if (!event.shiftKey) this.select(pick);
    this.onPick?.(pick, event.shiftKey);
  }

  private nodesOnView(positions: Float32Array, width: number, height: number) {
    const camera = this.rig.camera;
    camera.updateMatrixWorld();
    const matrix = new THREE.Matrix4().multiplyMatrices(
      camera.projectionMatrix,
      camera.matrixWorldInverse,
    );
    return projectToScreen(positions, matrix.elements, width, height);
  }

  /** The roadmap nodes shown inside a rectangle of the view (CSS pixels), by row. */
  nodesInside(rect: Region): number[] {
    const data = this.roadmap.data;
    if (data === null || !this.roadmap.group.visible || !this.roadmap.currentStyle.showNodes)
      return [];
    const { width, height } = this.viewSize();
    return nodesInRect(
      this.nodesOnView(data.positions, width, height),
      rect,
      this.roadmap.shownNodes,
    );
  }

  /** Box selection: while on, a drag in the view draws a box (instead of turning the camera)
   * and reports the nodes inside it. */
  setBoxSelect(onSelect: ((rows: number[], adding: boolean) => void) | null): void {
    this.boxSelect = onSelect;
    this.rig.controls.enabled = onSelect === null;
  }

  private boxSelect: ((rows: number[], adding: boolean) => void) | null = null;
  private boxElement: HTMLDivElement | null = null;

  private dragBox(event: PointerEvent, phase: "move" | "up"): void {
    const down = this.pointerDown;
    if (this.boxSelect === null || down === null) return;
    if (phase === "move" ? (event.buttons & 1) === 0 : event.button !== 0) return;
    const rect = this.renderer.domElement.getBoundingClientRect();
    const box: Region = {
      x: down.x - rect.left,
      y: down.y - rect.top,
      width: event.clientX - down.x,
      height: event.clientY - down.y,
    };
    if (phase === "up") {
      this.boxElement?.remove();
      this.boxElement = null;
      if (Math.abs(box.width) > 4 || Math.abs(box.height) > 4)
        this.boxSelect(this.nodesInside(box), event.shiftKey);
      return;
    }
    if (this.boxElement === null) {
      this.boxElement = document.createElement("div");
      this.boxElement.className = "vizmo-box-select";
      this.boxElement.dataset["testid"] = "box-select";
      this.container.appendChild(this.boxElement);
    }
    Object.assign(this.boxElement.style, {
      left: `${Math.min(box.x, box.x + box.width)}px`,
      top: `${Math.min(box.y, box.y + box.height)}px`,
      width: `${Math.abs(box.width)}px`,
      height: `${Math.abs(box.height)}px`,
    });
  }

  /** The roadmap node, else edge, else body under a point of the view (CSS pixels). */
  pickAt(x: number, y: number): Pick {
    const data = this.roadmap.data;
    const { width, height } = this.viewSize();
    if (data !== null && this.roadmap.group.visible) {
      const screen = this.nodesOnView(data.positions, width, height);
      const { showNodes, showEdges } = this.roadmap.currentStyle;
      const node = showNodes ? nearestNode(screen, x, y, PICK_RADIUS, this.roadmap.shownNodes) : -1;
      if (node >= 0) return { kind: "node", row: node };
      const edge = showEdges
        ? nearestEdge(screen, data.edges, x, y, PICK_RADIUS / 2, (e) => this.roadmap.edgeShown(e))
        : -1;
      if (edge >= 0)
        return {
          kind: "edge",
          row: edge,
          from: data.edges[2 * edge]!,
          to: data.edges[2 * edge + 1]!,
        };
    }
    if (!this.bodies.group.visible) return null;
    const raycaster = new THREE.Raycaster();
    raycaster.setFromCamera(
      new THREE.Vector2((x / width) * 2 - 1, 1 - (y / height) * 2),
      this.rig.camera,
    );
    const hit = raycaster.intersectObjects(
      this.bodies.group.children.filter((o) => o.visible),
      false,
    )[0];
    if (hit === undefined) return null;
    const index = this.bodies.group.children.indexOf(hit.object);
    return index >= 0 ? { kind: "body", index } : null;
  }

  // -- drawing -----------------------------------------------------------------------------

  requestRender(): void {
    this.needsRender = true;
  }

  private viewSize(): { width: number; height: number } {
    return {
      width: Math.max(this.container.clientWidth, 1),
      height: Math.max(this.container.clientHeight, 1),
    };
  }

  /** Fits the drawing buffer and camera to the container (also called on its resize). */
  resize(): void {
    const { width, height } = this.viewSize();
    this.renderer.setSize(width, height, false);
    this.renderer.domElement.style.width = `${width}px`;
    this.renderer.domElement.style.height = `${height}px`;
    this.labels.setSize(width, height);
    this.rig.setAspect(width / height);
    this.requestRender();
  }

  private loop = (now: number): void => {
    if (!this.running) return;
    const seconds = Math.min((now - this.last) / 1000, 0.25);
    this.last = now;
    if (this.player.state.playing) {
      if (this.player.advance(seconds)) this.showFrame();
      else if (!this.player.state.playing) this.showFrame();
    }
    if (this.needsRender && this.drawsOnScreen) this.draw();
    requestAnimationFrame(this.loop);
  };

  /** Renders now; keeps the CPU time of recent frames for the benchmarks. */
  draw(): void {
    const started = performance.now();
    this.needsRender = false;
    this.renderer.render(this.scene, this.rig.camera);
    this.labels.render(this.scene, this.rig.camera);
    if (this.loadedAt !== null && this.firstFrameAt === null) {
      // Once per scene: read a pixel back, which waits until the GPU has drawn the frame
      // (gl.finish returns before a software GL has), so the time is that of the drawn frame.
      const gl = this.renderer.getContext();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
      this.firstFrameAt = performance.now();
      this.dropWarmUp?.();
      this.dropWarmUp = null;
    }
    this.frameTimes.push(performance.now() - started);
    if (this.frameTimes.length > FRAME_TIMES_KEPT) this.frameTimes.shift();
  }

  // -- pictures ----------------------------------------------------------------------------

  /** The view (or a region of it, CSS pixels) rendered at width x height, as PNG. */
  async screenshot(width: number, height: number, region?: Region): Promise<Blob> {
    return pixelsToPng(this.pixels(width, height, { region }));
  }

  /** The view rendered offscreen at width x height (see {@link CaptureOptions}), labels drawn
   * over it. */
  pixels(width: number, height: number, options: Omit<CaptureOptions, "viewSize"> = {}): ImageData {
    const view = this.viewSize();
    const image = renderToPixels(this.renderer, this.scene, this.rig.camera, width, height, {
      ...options,
      viewSize: view,
    });
    const region = options.region ?? { x: 0, y: 0, width: view.width, height: view.height };
    this.drawLabels(image, region);
    return image;
  }

  /** Paints the query labels into an image of a region of the view, framed as
   * {@link renderToPixels} frames it (the region widened or narrowed to the image's aspect). */
  private drawLabels(image: ImageData, region: Region): void {
    const view = this.viewSize();
    const frame = viewOffset(view, image.width / image.height, region);
    const labels: { text: string; color: string; x: number; y: number }[] = [];
    const p = new THREE.Vector3();
    if (!this.queries.group.visible) return;
    this.queries.group.updateMatrixWorld();
    this.queries.group.traverse((o) => {
      const element = (o as { element?: HTMLElement }).element;
      if (element === undefined) return;
      p.setFromMatrixPosition(o.matrixWorld).project(this.rig.camera);
      if (p.z > 1) return;
      const x = ((p.x + 1) / 2) * view.width;
      const y = ((1 - p.y) / 2) * view.height;
      labels.push({ text: element.textContent ?? "", color: element.style.color, x, y });
    });
    if (labels.length === 0) return;
    const canvas = new OffscreenCanvas(image.width, image.height);
    const context = canvas.getContext("2d")!;
    context.putImageData(image, 0, 0);
    const scale = image.height / frame.height;
    context.font = `bold ${Math.round(14 * scale)}px sans-serif`;
    context.textAlign = "center";
    context.textBaseline = "middle";
    for (const label of labels) {
      context.fillStyle = label.color;
      context.fillText(label.text, (label.x - frame.x) * scale, (label.y - frame.y) * scale);
    }
    image.data.set(context.getImageData(0, 0, image.width, image.height).data);
  }

  // -- the test hook -----------------------------------------------------------------------

  stats(): ViewStats {
    const info = this.renderer.info.render;
    const invalid = this.roadmap.invalidCounts();
    return {
      ready: this.ready,
      bodies: this.bodies.count,
      visibleBodies: this.bodies.group.visible
        ? Array.from({ length: this.bodies.count }, (_, i) => this.bodies.modeOf(i)).filter(
            (m) => m !== "hidden",
          ).length
        : 0,
      roadmapNodes: this.roadmap.data?.nodeCount ?? 0,
      roadmapEdges: this.roadmap.data?.edgeCount ?? 0,
      drawnNodes: this.roadmap.group.visible ? this.roadmap.drawnNodes : 0,
      drawnEdges: this.roadmap.group.visible ? this.roadmap.drawnEdges : 0,
      curvedEdges: this.roadmap.group.visible ? this.roadmap.drawnCurved : 0,
      components: this.document?.roadmap?.components ?? 0,
      pathFrames: this.path.frameCount,
      frame: this.player.frame,
      playing: this.player.state.playing,
      ghosts: this.path.group.visible ? this.path.ghostCount : 0,
      colliding: this.bodies.collidingCount(),
      collidingFrames: this.pathValidity?.invalid ?? 0,
      invalidNodes: invalid.nodes,
      invalidEdges: invalid.edges,
      queryMarkers: this.queries.group.visible ? this.queries.markerCount : 0,
      labels: this.queries.group.visible ? this.queries.labelCount : 0,
      nodeRobots: this.roadmap.group.visible ? this.nodeRobots.count : 0,
      drawCalls: info.calls,
      programs: this.renderer.info.programs?.length ?? 0,
      frameTimes: [...this.frameTimes],
      firstFrameMs: this.firstFrameAt,
      selection: this.selected,
      componentColors: Array.from({ length: Math.min(this.palette.length / 3, 16) }, (_, c) =>
        rgbToHex([this.palette[3 * c]!, this.palette[3 * c + 1]!, this.palette[3 * c + 2]!]),
      ),
      gizmo: this.gizmo.attached,
    };
  }

  /** Where the gizmo's centre is on the view (CSS pixels), for tests that drag it. */
  gizmoOnScreen(): [number, number] | null {
    if (!this.gizmo.attached) return null;
    return this.onScreen(this.gizmo.position(new THREE.Vector3()));
  }

  /** The screen direction (unit, CSS pixels) of each world axis at the gizmo, for tests that
   * drag along one. */
  gizmoDirections(): [number, number][] {
    const at = this.gizmo.position(new THREE.Vector3());
    const [x0, y0] = this.onScreen(at);
    const step = this.sceneBox().getSize(new THREE.Vector3()).length() / 100;
    return [0, 1, 2].map((axis) => {
      const [x, y] = this.onScreen(at.clone().setComponent(axis, at.getComponent(axis) + step));
      const length = Math.hypot(x - x0, y - y0) || 1;
      return [(x - x0) / length, (y - y0) / length];
    });
  }

  /** Where bodies are (their world positions), for tests that watch them move. */
  bodyPositions(indices: readonly number[]): [number, number, number][] {
    const m = new THREE.Matrix4();
    const p = new THREE.Vector3();
    return indices.map((i) => p.setFromMatrixPosition(this.bodies.matrixOf(i, m)).toArray());
  }

  private onScreen(point: THREE.Vector3): [number, number] {
    const { width, height } = this.viewSize();
    const p = point.clone().project(this.rig.camera);
    return [((p.x + 1) / 2) * width, ((1 - p.y) / 2) * height];
  }

  /** Where roadmap nodes are on the view (CSS pixels), for tests that click them. */
  nodesOnScreen(rows: readonly number[]): [number, number][] {
    const data = this.roadmap.data;
    if (data === null) return [];
    const camera = this.rig.camera;
    camera.updateMatrixWorld();
    const p = new THREE.Vector3();
    const { width, height } = this.viewSize();
    return rows.map((row) => {
      p.fromArray(data.positions, 3 * row).project(camera);
      return [((p.x + 1) / 2) * width, ((1 - p.y) / 2) * height];
    });
  }

  dispose(): void {
    this.gizmo.dispose();
    this.running = false;
    this.resizeObserver.disconnect();
    this.rig.dispose();
    this.bodies.clear();
    this.roadmap.dispose();
    this.path.clear();
    this.queries.clear();
    this.nodeRobots.clear();
    this.clearHelpers();
    this.dropWarmUp?.();
    this.renderer.dispose();
    this.renderer.forceContextLoss();
    this.renderer.domElement.remove();
    this.labels.domElement.remove();
  }
}
