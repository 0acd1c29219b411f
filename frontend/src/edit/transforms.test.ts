import * as THREE from "three";
import { describe, expect, it } from "vitest";
import type { SceneDof } from "@vizmo/shared-schema";
import {
  baseMatrix,
  movedBase,
  movedTransform,
  matrixTransform,
  transformMatrix,
} from "./transforms";

const dof = (
  name: string,
  kind: SceneDof["kind"],
  lower: number | null = null,
  upper: number | null = null,
): SceneDof => ({
  name,
  kind,
  lower,
  upper,
  unit: kind === "position" ? "length" : "radian",
});
const FREE = ["x", "y", "z"]
  .map((n) => dof(n, "position"))
  .concat(["rx", "ry", "rz"].map((n) => dof(n, "rotation")));
const PLANAR = [dof("x", "position", -1, 1), dof("y", "position", -1, 1), dof("rz", "rotation")];

const apply = (m: THREE.Matrix4, v: [number, number, number]) =>
  new THREE.Vector3(...v)
    .applyMatrix4(m)
    .toArray()
    .map((x) => Math.round(x * 1e9) / 1e9 + 0);

describe("transforms", () => {
  it("uses R = Rz·Ry·Rx, as the backend", () => {
    const m = transformMatrix({ position: [0, 0, 0], rotation: [Math.PI / 2, 0, Math.PI / 2] });
    // Rx first takes y to z, then Rz leaves z; x stays x under Rx, then Rz takes it to y
    expect(apply(m, [1, 0, 0])).toEqual([0, 1, 0]);
    expect(apply(m, [0, 1, 0])).toEqual([0, 0, 1]);
  });

  it("reads back the transform it made", () => {
    const t = {
      position: [1, -2, 3] as [number, number, number],
      rotation: [0.3, -0.4, 1.2] as [number, number, number],
    };
    const back = matrixTransform(transformMatrix(t));
    back.position.forEach((v, i) => expect(v).toBeCloseTo(t.position[i]!, 12));
    back.rotation.forEach((v, i) => expect(v).toBeCloseTo(t.rotation[i]!, 12));
  });

  it("moves a placement by a world motion", () => {
    const delta = new THREE.Matrix4().makeTranslation(1, 0, 0);
    const moved = movedTransform({ position: [0, 2, 0], rotation: [0, 0, 0.5] }, delta);
    expect(moved.position).toEqual([1, 2, 0]);
    expect(moved.rotation[2]).toBeCloseTo(0.5, 12);
  });

  it("moves a free base in all six DOFs and keeps the joints", () => {
    const dofs = [...FREE, dof("j0", "joint")];
    const config = [0, 0, 0, 0, 0, 0, 0.7];
    const delta = new THREE.Matrix4().makeRotationZ(0.25).setPosition(1, 2, 3);
    const moved = movedBase(dofs, config, delta);
    expect(moved.slice(0, 3)).toEqual([1, 2, 3]);
    expect(moved[5]).toBeCloseTo(0.25, 12);
    expect(moved[6]).toBe(0.7);
    expect(baseMatrix(dofs, moved).equals(delta)).toBe(true);
  });

  it("keeps a planar base in the plane and within its bounds", () => {
    const delta = new THREE.Matrix4().makeTranslation(5, 0.5, 9);
    expect(movedBase(PLANAR, [0, 0, 0], delta)).toEqual([1, 0.5, 0]);
  });
});
