import * as THREE from "three";
import { describe, expect, it } from "vitest";
import type { MultiBody } from "@vizmo/shared-schema";
import { dhMatrix, restTransforms } from "./robotKinematics";

const DEG = Math.PI / 180;
const I = {
  position: [0, 0, 0] as [number, number, number],
  rotation: [0, 0, 0] as [number, number, number],
};

/** Rows of the rotation, then the translation, of a matrix. */
function parts(m: THREE.Matrix4): { rotation: number[]; position: number[] } {
  const e = m.elements; // column-major
  return {
    rotation: [e[0], e[4], e[8], e[1], e[5], e[9], e[2], e[6], e[10]] as number[],
    position: [e[12], e[13], e[14]] as number[],
  };
}

const expectClose = (found: number[], expected: number[]) =>
  found.forEach((v, i) => expect(v).toBeCloseTo(expected[i]!, 10));

describe("dhMatrix", () => {
  it("is RotX(alpha) TransX(a) RotZ(theta) TransZ(d)", () => {
    const [alpha, a, d, theta] = [0.7, 0.4, -0.3, 1.1];
    const expected = new THREE.Matrix4()
      .makeRotationX(alpha)
      .multiply(new THREE.Matrix4().makeTranslation(a, 0, 0))
      .multiply(new THREE.Matrix4().makeRotationZ(theta))
      .multiply(new THREE.Matrix4().makeTranslation(0, 0, d));
    expectClose(dhMatrix(alpha, a, d, theta).elements, expected.elements);
  });
});

describe("restTransforms", () => {
  // a fixed base, a revolute link on it and a prismatic one on that, the joints out of order;
  // the expected values are vizmo.kinematics.forward.KinematicTree(...).rest_transforms()
  const robot: MultiBody = {
    kind: "active",
    moving: false,
    bodies: [
      {
        mesh: "a.g",
        recenter: "com",
        base_type: "fixed",
        transform: { position: [1, 2, 0], rotation: [0, 0, 90 * DEG] },
      },
      { mesh: "b.g", recenter: "com", base_type: "joint" },
      { mesh: "c.g", recenter: "com", base_type: "joint" },
    ],
    joints: [
      {
        parent: 1,
        child: 2,
        kind: "prismatic",
        limits: [[0, 1]],
        to_dh: { position: [0.5, 0, 0], rotation: [0, 0, 0] },
        dh: { alpha: 0, a: 0.1, d: 0.3, theta: 0 },
        to_child: I,
      },
      {
        parent: 0,
        child: 1,
        kind: "revolute",
        limits: [[-1, 1]],
        to_dh: { position: [0.3, 0, 0.1], rotation: [10 * DEG, 20 * DEG, 30 * DEG] },
        dh: { alpha: 90 * DEG, a: 0.5, d: 0.2, theta: 30 * DEG },
        to_child: { position: [0.5, 0, 0], rotation: [0, 45 * DEG, 0] },
      },
    ],
  };

  it("places every body as the backend does", () => {
    const [base, first, second] = restTransforms(robot).map((m) => parts(m!));
    expectClose(base!.position, [1, 2, 0]);
    expectClose(base!.rotation, [0, -1, 0, 1, 0, 0, 0, 0, 1]);
    const rotation = [
      -0.918161973623, 0.219310179679, 0.329972173498, 0.320362511221, -0.079088907459,
      0.943987715027, 0.233123254091, 0.972444337639, 0.002357667466,
    ];
    expectClose(first!.position, [0.733633170509, 3.242108072168, -0.02039017566]);
    expectClose(first!.rotation, rotation);
    expectClose(second!.position, [0.281727638385, 3.717521893408, 0.120191077035]);
    expectClose(second!.rotation, rotation);
  });

  it("leaves a body that hangs on no placed body unplaced", () => {
    const orphan = { ...robot, joints: [robot.joints![0]!] };
    expect(restTransforms(orphan).map((m) => m !== null)).toEqual([true, false, false]);
  });

  it("places a free base at its transform (the origin)", () => {
    const free: MultiBody = {
      kind: "active",
      moving: false,
      bodies: [{ mesh: "a.g", recenter: "com", base_type: "planar", base_motion: "rotational" }],
    };
    expect(restTransforms(free)[0]!.equals(new THREE.Matrix4())).toBe(true);
  });
});
