/**
 * Poses between the model's numbers and three.js matrices, in the backend's conventions
 * (vizmo.kinematics.rotations): Euler angles (rx, ry, rz) in radians with R = Rz·Ry·Rx, which
 * is three.js's Euler order "ZYX". A gizmo moves a body by a rigid motion D of the world; the
 * new placement of what it moved is D·P, whatever offsets the body's mesh carries.
 */
import * as THREE from "three";
import type { SceneDof, Transform } from "@vizmo/shared-schema";

export const EULER_ORDER = "ZYX";

export function transformMatrix(transform: Transform): THREE.Matrix4 {
  const [x, y, z] = transform.position;
  const [rx, ry, rz] = transform.rotation;
  const rotation = new THREE.Matrix4().makeRotationFromEuler(
    new THREE.Euler(rx, ry, rz, EULER_ORDER),
  );
  return rotation.setPosition(x, y, z);
}

export function matrixTransform(matrix: THREE.Matrix4): Transform {
  const position = new THREE.Vector3().setFromMatrixPosition(matrix);
  const euler = new THREE.Euler().setFromRotationMatrix(matrix, EULER_ORDER);
  return {
    position: [position.x, position.y, position.z],
    rotation: [euler.x, euler.y, euler.z],
  };
}

/** `transform` moved by the world motion `delta` (D·P). */
export function movedTransform(transform: Transform, delta: THREE.Matrix4): Transform {
  return matrixTransform(delta.clone().multiply(transformMatrix(transform)));
}

const BASE_NAMES = ["x", "y", "z", "rx", "ry", "rz"] as const;

/** Columns of the first base's DOFs by name (x y z rx ry rz; absent ones -1). */
export function baseColumns(
  dofs: readonly SceneDof[],
): Record<(typeof BASE_NAMES)[number], number> {
  const prefix = dofs.some((d) => d.name.startsWith("b0.")) ? "b0." : "";
  const column = (name: string) => dofs.findIndex((d) => d.name === prefix + name);
  return {
    x: column("x"),
    y: column("y"),
    z: column("z"),
    rx: column("rx"),
    ry: column("ry"),
    rz: column("rz"),
  };
}

/** The gizmo axes a base can move along: all three in 3D, a planar base's own in 2D. */
export function gizmoAxes(dofs: readonly SceneDof[]): { x: boolean; y: boolean; z: boolean } {
  const c = baseColumns(dofs);
  const planar = c.z < 0;
  return { x: c.x >= 0 || !planar, y: c.y >= 0 || !planar, z: !planar };
}

/** Can a gizmo move this robot's base (has it a position DOF)? */
export function hasFreeBase(dofs: readonly SceneDof[]): boolean {
  const c = baseColumns(dofs);
  return c.x >= 0 || c.y >= 0 || c.z >= 0;
}

/** The placement of a robot's base at a configuration. */
export function baseMatrix(dofs: readonly SceneDof[], config: readonly number[]): THREE.Matrix4 {
  const c = baseColumns(dofs);
  const at = (i: number) => (i >= 0 ? config[i]! : 0);
  return transformMatrix({
    position: [at(c.x), at(c.y), at(c.z)],
    rotation: [at(c.rx), at(c.ry), at(c.rz)],
  });
}

/** The configuration that places a base as `transform` does (a moving obstacle's rest
 * placement as a configuration): its base DOFs from the transform, the others 0, all within
 * their bounds. */
export function baseConfiguration(dofs: readonly SceneDof[], transform: Transform): number[] {
  const c = baseColumns(dofs);
  const out = dofs.map((d) => clamp(0, d));
  const values: [number, number][] = [
    [c.x, transform.position[0]],
    [c.y, transform.position[1]],
    [c.z, transform.position[2]],
    [c.rx, transform.rotation[0]],
    [c.ry, transform.rotation[1]],
    [c.rz, transform.rotation[2]],
  ];
  for (const [column, value] of values) if (column >= 0) out[column] = clamp(value, dofs[column]!);
  return out;
}

/**
 * The configuration with its base moved by the world motion `delta`; the base DOFs a robot does
 * not have (a planar one's z, rx, ry) stay out: the motion is projected onto those it has (the
 * gizmo offers a planar robot only its own axes).
 */
export function movedBase(
  dofs: readonly SceneDof[],
  config: readonly number[],
  delta: THREE.Matrix4,
): number[] {
  const moved = movedTransform(matrixTransform(baseMatrix(dofs, config)), delta);
  const c = baseColumns(dofs);
  const out = [...config];
  const put = (column: number, value: number) => {
    if (column >= 0) out[column] = clamp(value, dofs[column]!);
  };
  const [x, y, z] = moved.position;
  put(c.x, x);
  put(c.y, y);
  put(c.z, z);
  const [rx, ry, rz] = moved.rotation;
  put(c.rx, rx);
  put(c.ry, ry);
  put(c.rz, rz);
  return out;
}

/** A value kept within a DOF's bounds (rotations unbounded by default). */
export function clamp(value: number, dof: SceneDof): number {
  const lo = dof.lower ?? -Infinity;
  const hi = dof.upper ?? Infinity;
  return Math.min(hi, Math.max(lo, value));
}
