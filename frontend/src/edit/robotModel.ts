/**
 * A robot under construction (the robot builder's state) and the MultiBody it becomes.
 *
 * The draft holds what the user types: angles in degrees, links and joints with stable ids so
 * that removing one does not renumber the references of the others. The MultiBody is the
 * backend's model (vizmo.model.environment): bodies and joints by index, angles in radians,
 * link 0 the base. Euler angles are (rx, ry, rz) with R = Rz·Ry·Rx, as everywhere in the model.
 * Primitive links become BYU `.g` meshes centred on their link frame.
 */
import type { Body, Joint, MultiBody, Transform } from "@vizmo/shared-schema";
import { hexToRgb } from "../scene/colors";

export type Vec3 = [number, number, number];

/** A box's sizes are along x (width), y (depth) and z (height); a cylinder's axis is z. */
export type Primitive =
  | { shape: "box"; width: number; depth: number; height: number }
  | { shape: "cylinder"; radius: number; height: number }
  | { shape: "sphere"; radius: number };

export type PrimitiveShape = Primitive["shape"];

/** A workspace mesh file (path relative to the workspace) or a primitive. */
export type LinkShape =
  { kind: "mesh"; path: string } | { kind: "primitive"; primitive: Primitive };

export interface LinkDraft {
  id: number;
  shape: LinkShape;
  /** "#rrggbb" */
  color: string;
}

/** A constant transform as typed: a position and Euler angles (rx, ry, rz) in degrees. */
export interface PoseDraft {
  position: Vec3;
  rotation: Vec3;
}

export type BaseType = Exclude<NonNullable<Body["base_type"]>, "joint">;
export type BaseMotion = NonNullable<Body["base_motion"]>;

export interface BaseDraft {
  type: BaseType;
  /** Planar and volumetric bases only. */
  motion: BaseMotion;
  /** A fixed base's placement; a free base starts at the origin. */
  pose: PoseDraft;
}

export type JointKind = Joint["kind"];

/** Denavit-Hartenberg parameters (Craig's convention) as typed: alpha and theta in degrees. */
export interface DhDraft {
  alpha: number;
  a: number;
  d: number;
  theta: number;
}

export interface JointDraft {
  id: number;
  /** Link ids. */
  parent: number;
  child: number;
  kind: JointKind;
  /** One (low, high) per DOF: degrees, or lengths for a prismatic joint. */
  limits: [number, number][];
  dh: DhDraft;
  toDh: PoseDraft;
  toChild: PoseDraft;
}

/** The first link is the base. */
export interface RobotDraft {
  links: LinkDraft[];
  base: BaseDraft;
  joints: JointDraft[];
  nextId: number;
}

const DEFAULT_COLOR = "#1a99e6";
const BASE_COLOR = "#4d4d59";

export const JOINT_KINDS: readonly JointKind[] = [
  "revolute",
  "prismatic",
  "spherical",
  "nonactuated",
];

const identityPose = (): PoseDraft => ({ position: [0, 0, 0], rotation: [0, 0, 0] });

export function defaultPrimitive(shape: PrimitiveShape): Primitive {
  if (shape === "box") return { shape, width: 1, depth: 0.2, height: 0.2 };
  if (shape === "cylinder") return { shape, radius: 0.1, height: 1 };
  return { shape, radius: 0.2 };
}

/** The joint's DOF names: a spherical joint's two values replace theta and alpha. */
export function dofNames(kind: JointKind): string[] {
  if (kind === "spherical") return ["theta", "alpha"];
  return kind === "nonactuated" ? [] : [kind === "prismatic" ? "d" : "theta"];
}

export const isAngular = (kind: JointKind): boolean => kind !== "prismatic";

function defaultLimits(kind: JointKind): [number, number][] {
  return dofNames(kind).map(() => (isAngular(kind) ? [-180, 180] : [0, 1]));
}

/** A robot with one base link (a fixed box) and no joints. */
export function newRobot(): RobotDraft {
  return {
    links: [
      {
        id: 0,
        shape: {
          kind: "primitive",
          primitive: { shape: "box", width: 0.6, depth: 0.6, height: 0.6 },
        },
        color: BASE_COLOR,
      },
    ],
    base: { type: "fixed", motion: "rotational", pose: identityPose() },
    joints: [],
    nextId: 1,
  };
}

/** Half the extent of a primitive along x: where a chain of links along x meets the next. */
function halfLength(shape: LinkShape): number {
  if (shape.kind === "mesh") return 0;
  const p = shape.primitive;
  const half = p.shape === "box" ? p.width / 2 : p.radius;
  return half > 0 ? half : 0;
}

/** A revolute joint hanging `child` on `parent`, its frames at the links' ends along x (as
 * the demo arm's: to_dh half the parent's length out, to_child half the child's). */
function chainJoint(id: number, parent: LinkDraft, child: LinkDraft): JointDraft {
  const toDh = identityPose();
  const toChild = identityPose();
  toDh.position[0] = halfLength(parent.shape);
  toChild.position[0] = halfLength(child.shape);
  return {
    id,
    parent: parent.id,
    child: child.id,
    kind: "revolute",
    limits: defaultLimits("revolute"),
    dh: { alpha: 0, a: 0, d: 0, theta: 0 },
    toDh,
    toChild,
  };
}

/** The draft with a new link; unless it is the base, a revolute joint hangs it on the last link. */
export function addLink(draft: RobotDraft, shape: LinkShape, color = DEFAULT_COLOR): RobotDraft {
  const link: LinkDraft = { id: draft.nextId, shape, color };
  const last = draft.links[draft.links.length - 1];
  const joints =
    last === undefined ? draft.joints : [...draft.joints, chainJoint(draft.nextId + 1, last, link)];
  return { ...draft, links: [...draft.links, link], joints, nextId: draft.nextId + 2 };
}

/** The draft without the link and the joints naming it. */
export function removeLink(draft: RobotDraft, id: number): RobotDraft {
  return {
    ...draft,
    links: draft.links.filter((l) => l.id !== id),
    joints: draft.joints.filter((j) => j.parent !== id && j.child !== id),
  };
}

/** The draft with a new joint: to the first non-base link that hangs on no joint (else the
 * last link) from the link before it. Needs two links. */
export function addJoint(draft: RobotDraft): RobotDraft {
  const children = new Set(draft.joints.map((j) => j.child));
  const rest = draft.links.slice(1);
  const child = rest.find((l) => !children.has(l.id)) ?? rest[rest.length - 1];
  if (child === undefined) return draft;
  const parent = draft.links[draft.links.indexOf(child) - 1]!;
  const joint = chainJoint(draft.nextId, parent, child);
  return { ...draft, joints: [...draft.joints, joint], nextId: draft.nextId + 1 };
}

export const removeJoint = (draft: RobotDraft, id: number): RobotDraft => ({
  ...draft,
  joints: draft.joints.filter((j) => j.id !== id),
});

/** The joint of another kind, with that kind's default limits. */
export const withJointKind = (joint: JointDraft, kind: JointKind): JointDraft => ({
  ...joint,
  kind,
  limits: defaultLimits(kind),
});

/** The size fields of a primitive, in the order the builder shows them. */
export function primitiveSizes(primitive: Primitive): [string, number][] {
  const p = primitive;
  if (p.shape === "box")
    return [
      ["width", p.width],
      ["depth", p.depth],
      ["height", p.height],
    ];
  if (p.shape === "cylinder")
    return [
      ["radius", p.radius],
      ["height", p.height],
    ];
  return [["radius", p.radius]];
}

/** The primitive with one of its `primitiveSizes` changed. */
export const withSize = (primitive: Primitive, size: string, value: number): Primitive =>
  ({ ...primitive, [size]: value }) as Primitive;

const finite = (values: readonly number[]): boolean => values.every(Number.isFinite);

function poseProblem(pose: PoseDraft, what: string): string | null {
  return finite([...pose.position, ...pose.rotation]) ? null : `${what}: every value must be set.`;
}

function linkProblems(link: LinkDraft, index: number): string[] {
  const name = `Link ${index}`;
  if (!/^#[0-9a-f]{6}$/i.test(link.color)) return [`${name}: the color must be #rrggbb.`];
  if (link.shape.kind === "mesh") {
    if (link.shape.path === "") return [`${name}: choose a mesh file.`];
    if (/\s/.test(link.shape.path))
      return [`${name}: the environment file cannot name a mesh with spaces in its path.`];
    return [];
  }
  const primitive = link.shape.primitive;
  return primitiveSizes(primitive)
    .filter(([, value]) => !(Number.isFinite(value) && value > 0))
    .map(([key]) => `${name}: the ${primitive.shape}'s ${key} must be a positive number.`);
}

function jointProblems(joint: JointDraft, index: number, links: Map<number, number>): string[] {
  const name = `Joint ${index}`;
  const problems: string[] = [];
  if (!links.has(joint.parent) || !links.has(joint.child))
    problems.push(`${name} names a link that does not exist.`);
  else if (joint.parent === joint.child)
    problems.push(`${name} joins link ${links.get(joint.parent)} to itself.`);
  if (links.get(joint.child) === 0)
    problems.push(`${name}: link 0 is the base, not a joint's child.`);
  const names = dofNames(joint.kind);
  if (joint.limits.length !== names.length)
    problems.push(`${name}: a ${joint.kind} joint has ${names.length} limits.`);
  joint.limits.forEach(([low, high], k) => {
    const what = names.length > 1 ? `the ${names[k]} limit` : "the limit";
    if (!finite([low, high])) problems.push(`${name}: ${what} needs both ends.`);
    else if (low > high) problems.push(`${name}: ${what}'s low end is above its high end.`);
  });
  const { alpha, a, d, theta } = joint.dh;
  if (!finite([alpha, a, d, theta])) problems.push(`${name}: every DH parameter must be set.`);
  for (const problem of [
    poseProblem(joint.toDh, `${name}'s transform to the DH frame`),
    poseProblem(joint.toChild, `${name}'s transform to the child`),
  ])
    if (problem !== null) problems.push(problem);
  return problems;
}

/** Links (by index) on a loop of `parentOf` (child -> parent). */
function loops(parentOf: Map<number, number>): number[] {
  const found = new Set<number>();
  for (const start of parentOf.keys()) {
    const chain: number[] = [];
    let node: number | undefined = start;
    while (node !== undefined && !chain.includes(node)) {
      chain.push(node);
      node = parentOf.get(node);
    }
    if (node !== undefined) for (const link of chain.slice(chain.indexOf(node))) found.add(link);
  }
  return [...found].sort((x, y) => x - y);
}

/**
 * What keeps the draft from being a robot, one message per problem (none: it is valid). The
 * links must form a tree under the base: every other link the child of exactly one joint,
 * and no loops.
 */
export function validateRobot(draft: RobotDraft): string[] {
  if (draft.links.length === 0) return ["A robot needs at least one link."];
  const problems = draft.links.flatMap(linkProblems);
  const index = new Map(draft.links.map((l, i) => [l.id, i]));
  if (draft.base.type === "fixed") {
    const problem = poseProblem(draft.base.pose, "The base's placement");
    if (problem !== null) problems.push(problem);
  }
  draft.joints.forEach((joint, j) => problems.push(...jointProblems(joint, j, index)));
  const parentsOf = new Map<number, number[]>();
  draft.joints.forEach((joint, j) => {
    const child = index.get(joint.child);
    if (child !== undefined && index.has(joint.parent) && joint.parent !== joint.child)
      parentsOf.set(child, [...(parentsOf.get(child) ?? []), j]);
  });
  const parentOf = new Map<number, number>();
  draft.links.forEach((_, i) => {
    if (i === 0) return;
    const joints = parentsOf.get(i) ?? [];
    if (joints.length === 0) problems.push(`Link ${i} hangs on no joint.`);
    else if (joints.length > 1)
      problems.push(`Link ${i} is the child of joints ${joints.join(", ")}: one joint only.`);
    else parentOf.set(i, index.get(draft.joints[joints[0]!]!.parent)!);
  });
  const loop = loops(parentOf);
  if (loop.length > 0)
    problems.push(`Links ${loop.join(", ")} form a loop: they never reach the base.`);
  return problems;
}

const DEGREE = Math.PI / 180;

/** Degrees times the environment reader's factor (vizmo.formats.numbers.DEGREE): the very
 * radians a file's "30" reads as when the user types 30. */
export const radians = (degrees: number): number => degrees * DEGREE;

const poseTransform = (pose: PoseDraft): Transform => ({
  position: [...pose.position],
  rotation: [radians(pose.rotation[0]), radians(pose.rotation[1]), radians(pose.rotation[2])],
});

function baseBody(base: BaseDraft): Pick<Body, "base_type" | "base_motion" | "transform"> {
  if (base.type === "fixed")
    return { base_type: "fixed", base_motion: null, transform: poseTransform(base.pose) };
  return {
    base_type: base.type,
    base_motion: base.motion,
    transform: poseTransform(identityPose()),
  };
}

/**
 * The robot as the backend's MultiBody (an active one): link i is body i, link 0 the base.
 * `meshNameOf` gives each link's mesh name as the environment file names it (relative to its
 * folder). Throws on a draft `validateRobot` finds problems with.
 */
export function toMultiBody(
  draft: RobotDraft,
  meshNameOf: (link: LinkDraft, index: number) => string,
): MultiBody {
  const problems = validateRobot(draft);
  if (problems.length > 0) throw new Error(problems[0]);
  const index = new Map(draft.links.map((l, i) => [l.id, i]));
  const bodies: Body[] = draft.links.map((link, i) => ({
    mesh: meshNameOf(link, i),
    color: [...hexToRgb(link.color), 1],
    recenter: "com",
    ...(i === 0
      ? baseBody(draft.base)
      : { base_type: "joint", base_motion: null, transform: poseTransform(identityPose()) }),
  }));
  const joints: Joint[] = draft.joints.map((joint) => {
    const scale = isAngular(joint.kind) ? radians : (v: number) => v;
    return {
      parent: index.get(joint.parent)!,
      child: index.get(joint.child)!,
      kind: joint.kind,
      limits: joint.limits.map(([low, high]) => [scale(low), scale(high)]),
      to_dh: poseTransform(joint.toDh),
      dh: {
        alpha: radians(joint.dh.alpha),
        a: joint.dh.a,
        d: joint.dh.d,
        theta: radians(joint.dh.theta),
      },
      to_child: poseTransform(joint.toChild),
    };
  });
  return { kind: "active", bodies, joints, adjacencies: [], label: null, moving: false };
}

/** A triangle mesh: flat x y z coordinates and 0-based vertex triples, wound outward. */
export interface MeshGeometry {
  vertices: number[];
  triangles: number[];
}

const SEGMENTS = 24;
const STACKS = 12;
/** cos and sin with the rounding noise of the quarter turns cleared (0, not 6e-17). */
const unit = (v: number): number => (Math.abs(v) < 1e-12 ? 0 : v);
const ring = (j: number): [number, number] => {
  const angle = (2 * Math.PI * j) / SEGMENTS;
  return [unit(Math.cos(angle)), unit(Math.sin(angle))];
};

function boxGeometry(width: number, depth: number, height: number): MeshGeometry {
  const vertices: number[] = [];
  for (let i = 0; i < 8; i++)
    vertices.push(
      (i & 1 ? 0.5 : -0.5) * width,
      (i & 2 ? 0.5 : -0.5) * depth,
      (i & 4 ? 0.5 : -0.5) * height,
    );
  // corner i has x from bit 0, y from bit 1, z from bit 2; each face counter-clockwise outside
  const faces = [
    [0, 4, 6, 2],
    [1, 3, 7, 5],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 2, 3, 1],
    [4, 5, 7, 6],
  ];
  return { vertices, triangles: faces.flatMap(([a, b, c, d]) => [a!, b!, c!, a!, c!, d!]) };
}

/** Triangles between two rings of SEGMENTS vertices starting at `upper` and `lower`. */
function band(upper: number, lower: number): number[] {
  const out: number[] = [];
  for (let j = 0; j < SEGMENTS; j++) {
    const k = (j + 1) % SEGMENTS;
    out.push(upper + j, lower + j, lower + k, upper + j, lower + k, upper + k);
  }
  return out;
}

/** Triangles fanning from vertex `apex` to the ring at `start`; `top` if the apex is above. */
function fan(apex: number, start: number, top: boolean): number[] {
  const out: number[] = [];
  for (let j = 0; j < SEGMENTS; j++) {
    const k = (j + 1) % SEGMENTS;
    out.push(...(top ? [apex, start + j, start + k] : [apex, start + k, start + j]));
  }
  return out;
}

function cylinderGeometry(radius: number, height: number): MeshGeometry {
  const vertices: number[] = [];
  for (const z of [height / 2, -height / 2])
    for (let j = 0; j < SEGMENTS; j++) {
      const [c, s] = ring(j);
      vertices.push(radius * c, radius * s, z);
    }
  vertices.push(0, 0, height / 2, 0, 0, -height / 2);
  const top = 2 * SEGMENTS;
  const triangles = [...band(0, SEGMENTS), ...fan(top, 0, true), ...fan(top + 1, SEGMENTS, false)];
  return { vertices, triangles };
}

/** A UV sphere: the poles and STACKS - 1 rings of SEGMENTS vertices. */
function sphereGeometry(radius: number): MeshGeometry {
  const vertices = [0, 0, radius];
  for (let k = 1; k < STACKS; k++) {
    const polar = (Math.PI * k) / STACKS;
    const z = unit(Math.cos(polar)) * radius;
    const r = Math.sin(polar) * radius;
    for (let j = 0; j < SEGMENTS; j++) {
      const [c, s] = ring(j);
      vertices.push(r * c, r * s, z);
    }
  }
  vertices.push(0, 0, -radius);
  const south = 1 + (STACKS - 1) * SEGMENTS;
  const triangles = fan(0, 1, true);
  for (let k = 1; k < STACKS - 1; k++)
    triangles.push(...band(1 + (k - 1) * SEGMENTS, 1 + k * SEGMENTS));
  triangles.push(...fan(south, 1 + (STACKS - 2) * SEGMENTS, false));
  return { vertices, triangles };
}

/** The closed triangle surface of a primitive, centred on the origin. */
export function primitiveGeometry(primitive: Primitive): MeshGeometry {
  if (primitive.shape === "box")
    return boxGeometry(primitive.width, primitive.depth, primitive.height);
  if (primitive.shape === "cylinder") return cylinderGeometry(primitive.radius, primitive.height);
  return sphereGeometry(primitive.radius);
}

/** BYU `.g` text of a mesh, as vizmo.formats.byu writes it: one part, triangles only. */
export function byuText(mesh: MeshGeometry): string {
  const count = mesh.triangles.length / 3;
  const lines = [`1 ${mesh.vertices.length / 3} ${count} ${3 * count}`, `1 ${count}`];
  for (let i = 0; i < mesh.vertices.length; i += 3)
    lines.push(
      mesh.vertices
        .slice(i, i + 3)
        .map(String)
        .join(" "),
    );
  for (let i = 0; i < mesh.triangles.length; i += 3) {
    const [a, b, c] = mesh.triangles.slice(i, i + 3);
    lines.push(`${a! + 1} ${b! + 1} -${c! + 1}`);
  }
  return lines.join("\n") + "\n";
}

export const primitiveMesh = (primitive: Primitive): string =>
  byuText(primitiveGeometry(primitive));

/** The folder of a workspace path ("" at the top). */
export function folderOf(path: string): string {
  const slash = path.lastIndexOf("/");
  return slash < 0 ? "" : path.slice(0, slash);
}

/** Workspace path `path` as seen from workspace folder `folder` (with ".." where needed). */
export function relativePath(folder: string, path: string): string {
  const from = folder === "" ? [] : folder.split("/");
  const to = path.split("/");
  let common = 0;
  while (common < from.length && common < to.length - 1 && from[common] === to[common]) common++;
  return [...from.slice(common).map(() => ".."), ...to.slice(common)].join("/");
}

/** Workspace paths for the primitive links' meshes, by link id: `robot-link-<k>.g` in
 * `folder` with the smallest k's that no path of `taken` has. */
export function primitiveFileNames(
  draft: RobotDraft,
  folder: string,
  taken: Iterable<string>,
): Map<number, string> {
  const used = new Set(taken);
  const names = new Map<number, string>();
  let k = 0;
  for (const link of draft.links) {
    if (link.shape.kind !== "primitive") continue;
    const path = () => (folder === "" ? "" : folder + "/") + `robot-link-${k}.g`;
    while (used.has(path())) k++;
    names.set(link.id, path());
    used.add(path());
  }
  return names;
}
