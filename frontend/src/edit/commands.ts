/**
 * The edit commands of the UI: each is a labelled edit of one file, plain JSON, sent to the
 * server which applies it to the file's draft and answers with the edit that undoes it (see
 * history.ts). Builders here turn what the user did into those edits; they hold no state.
 */
import * as THREE from "three";
import type { Body, Boundary, Edit, EdgeRow, MultiBody } from "@vizmo/shared-schema";
import type { EnvironmentModel } from "../api/edits";
import { movedTransform } from "./transforms";

export interface Command {
  /** What the user did, in words (the history shows it). */
  label: string;
  /** The file the edit changes. */
  file: string;
  edit: Edit;
}

const multibodyOf = (env: EnvironmentModel, index: number): MultiBody => {
  const found = env.multibodies?.[index];
  if (found === undefined) throw new Error(`the environment has no multibody ${index}`);
  return found;
};

/** The bodies a multibody's placement is given by: those no joint moves. */
export function baseBodies(multibody: MultiBody): number[] {
  const children = new Set((multibody.joints ?? []).map((j) => j.child));
  return multibody.bodies.map((_, i) => i).filter((i) => !children.has(i));
}

export function nameOf(multibody: MultiBody, index: number): string {
  return multibody.label ?? `${multibody.kind === "active" ? "robot" : "obstacle"} ${index}`;
}

const put = (file: string, index: number, multibody: MultiBody, label: string): Command => ({
  label,
  file,
  edit: { op: "put_multibody", index, multibody, insert: false },
});

/** The multibody moved by a world motion (a gizmo's drag): its base bodies, D·P each. */
export function movedMultibody(multibody: MultiBody, delta: THREE.Matrix4): MultiBody {
  const bases = new Set(baseBodies(multibody));
  const bodies = multibody.bodies.map((body, i): Body => {
    if (!bases.has(i)) return body;
    const transform = body.transform ?? { position: [0, 0, 0], rotation: [0, 0, 0] };
    return { ...body, transform: movedTransform(transform, delta) };
  });
  return { ...multibody, bodies };
}

export function moveMultibody(
  env: EnvironmentModel,
  file: string,
  index: number,
  delta: THREE.Matrix4,
): Command {
  const multibody = multibodyOf(env, index);
  return put(file, index, movedMultibody(multibody, delta), `move ${nameOf(multibody, index)}`);
}

/** Places the first base body at `transform` (typed numbers), the others following. */
export function placeMultibody(
  env: EnvironmentModel,
  file: string,
  index: number,
  transform: NonNullable<Body["transform"]>,
): Command {
  const multibody = multibodyOf(env, index);
  const first = multibody.bodies[baseBodies(multibody)[0] ?? 0]!;
  const now = first.transform ?? { position: [0, 0, 0], rotation: [0, 0, 0] };
  const from = new THREE.Matrix4().compose(
    new THREE.Vector3(...now.position),
    new THREE.Quaternion().setFromEuler(new THREE.Euler(...now.rotation, "ZYX")),
    new THREE.Vector3(1, 1, 1),
  );
  const to = new THREE.Matrix4().compose(
    new THREE.Vector3(...transform.position),
    new THREE.Quaternion().setFromEuler(new THREE.Euler(...transform.rotation, "ZYX")),
    new THREE.Vector3(1, 1, 1),
  );
  const delta = to.multiply(from.invert());
  return put(file, index, movedMultibody(multibody, delta), `place ${nameOf(multibody, index)}`);
}

/**
 * An obstacle made moving (a free base that turns: planar in a 2D scene, volumetric in 3D, so
 * that a path can move it) or static again, standing where it stood.
 */
export function setMoving(
  env: EnvironmentModel,
  file: string,
  index: number,
  moving: boolean,
): Command {
  const multibody = multibodyOf(env, index);
  const boundary = env.boundary;
  const dimension =
    boundary?.shape === "sphere" ? (boundary.center?.length ?? 3) : (boundary?.ranges?.length ?? 3);
  const bases = new Set(baseBodies(multibody));
  const bodies = multibody.bodies.map((body, i): Body => {
    if (!bases.has(i)) return body;
    if (!moving) return { ...body, base_type: null, base_motion: null };
    return {
      ...body,
      base_type: dimension === 2 ? "planar" : "volumetric",
      base_motion: "rotational",
    };
  });
  const name = nameOf(multibody, index);
  return put(
    file,
    index,
    { ...multibody, bodies, moving },
    moving ? `make ${name} moving` : `make ${name} static`,
  );
}

export function recolorMultibody(
  env: EnvironmentModel,
  file: string,
  index: number,
  rgba: [number, number, number, number],
): Command {
  const multibody = multibodyOf(env, index);
  const bodies = multibody.bodies.map((body) => ({ ...body, color: rgba }));
  return put(file, index, { ...multibody, bodies }, `color ${nameOf(multibody, index)}`);
}

export function addMultibody(
  env: EnvironmentModel,
  file: string,
  multibody: MultiBody,
  label: string,
): Command {
  const index = env.multibodies?.length ?? 0;
  return { label, file, edit: { op: "put_multibody", index, multibody, insert: true } };
}

/** A passive obstacle of one mesh (named relative to the environment file) at a point. */
export function newObstacle(
  mesh: string,
  position: [number, number, number],
  color: [number, number, number, number],
): MultiBody {
  return {
    kind: "passive",
    moving: false,
    bodies: [{ mesh, color, recenter: "com", transform: { position, rotation: [0, 0, 0] } }],
  };
}

export function duplicateMultibody(
  env: EnvironmentModel,
  file: string,
  index: number,
  offset: [number, number, number],
): Command {
  const multibody = multibodyOf(env, index);
  const copy = movedMultibody(multibody, new THREE.Matrix4().makeTranslation(...offset));
  return addMultibody(env, file, copy, `duplicate ${nameOf(multibody, index)}`);
}

export function removeMultibody(env: EnvironmentModel, file: string, index: number): Command {
  const multibody = multibodyOf(env, index);
  return {
    label: `delete ${nameOf(multibody, index)}`,
    file,
    edit: { op: "remove_multibody", index },
  };
}

export function setBoundary(file: string, boundary: Boundary | null): Command {
  return {
    label: boundary === null ? "remove the bounding box" : "set the bounding box",
    file,
    edit: { op: "set_boundary", boundary },
  };
}

// -- roadmaps --------------------------------------------------------------------------------

export function addNodes(file: string, configs: number[][]): Command {
  return {
    label: configs.length === 1 ? "add a node" : `add ${configs.length} nodes`,
    file,
    edit: { op: "put_nodes", ids: null, configs },
  };
}

export function moveNode(file: string, id: number, config: number[]): Command {
  return {
    label: `move node ${id}`,
    file,
    edit: { op: "put_nodes", ids: [id], configs: [config] },
  };
}

export function removeNodes(file: string, ids: number[]): Command {
  return {
    label: ids.length === 1 ? `delete node ${ids[0]}` : `delete ${ids.length} nodes`,
    file,
    edit: { op: "remove_nodes", ids },
  };
}

export function removeEdges(file: string, pairs: [number, number][]): Command {
  const [first] = pairs;
  return {
    label:
      pairs.length === 1 && first
        ? `delete edge ${first[0]}–${first[1]}`
        : `delete ${pairs.length} edges`,
    file,
    edit: { op: "remove_edges", pairs },
  };
}

/** An edge between two nodes, which the server checks with the local planner. */
export function connectNodes(file: string, source: number, target: number): Command {
  const row: EdgeRow = { source, target, weight: null, planner: -1, intermediates: [] };
  return {
    label: `connect ${source}–${target}`,
    file,
    edit: { op: "put_edges", edges: [row], both_ways: null, check: true },
  };
}

export function mergeNodes(file: string, keep: number, ids: number[]): Command {
  return {
    label: `merge ${ids.length + 1} nodes into ${keep}`,
    file,
    edit: { op: "merge_nodes", keep, ids },
  };
}

// -- paths and queries -----------------------------------------------------------------------

/** Robot index -> its configuration rows. */
export type Rows = Record<string, number[][]>;

/** Frames are counted from 1 in labels, as the timeline does. */
export function putFrames(file: string, index: number, configs: Rows, insert: boolean): Command {
  return {
    label: insert ? `insert frame ${index + 1}` : `change frame ${index + 1}`,
    file,
    edit: { op: "put_frames", index, configs, insert, node_ids: null },
  };
}

export function removeFrames(file: string, index: number, count: number): Command {
  return {
    label:
      count === 1 ? `delete frame ${index + 1}` : `delete frames ${index + 1}–${index + count}`,
    file,
    edit: { op: "remove_frames", index, count },
  };
}

/** A moving obstacle's own frames in the path (none: it stands at rest again). */
export function putMotion(
  file: string,
  obstacle: number,
  configs: number[][],
  label: string,
): Command {
  return { label, file, edit: { op: "put_motion", obstacle, configs } };
}

export function putQuery(file: string, index: number, waypoints: Rows, insert: boolean): Command {
  return {
    label: insert ? `add query ${index + 1}` : `change query ${index + 1}`,
    file,
    edit: { op: "put_query", index, waypoints, insert },
  };
}

export function removeQuery(file: string, index: number): Command {
  return { label: `delete query ${index + 1}`, file, edit: { op: "remove_query", index } };
}
