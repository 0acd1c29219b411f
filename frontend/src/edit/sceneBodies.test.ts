import { describe, expect, it } from "vitest";
import type { SceneDocument } from "@vizmo/shared-schema";
import {
  bodiesNamed,
  deletionShiftsPath,
  multibodyOfBody,
  robotMultibody,
  standingConfigs,
} from "./sceneBodies";

const body = (name: string, multibody: number) => ({
  name,
  multibody,
  body: 0,
  mesh: "m",
  color: [1, 1, 1, 1],
  texture: null,
  matrix: [],
});
const doc = {
  bodies: [
    body("robot/0/0", 0),
    body("robot/0/1", 0),
    body("obstacle/0", 1),
    body("obstacle/1", 2),
  ],
  multibodies: [
    { index: 0, kind: "active", robot: 0, bodies: [0, 1], configuration: [1, 2] },
    { index: 1, kind: "passive", robot: null, bodies: [2], configuration: null },
    { index: 2, kind: "passive", robot: null, bodies: [3], configuration: null },
  ],
} as unknown as SceneDocument;

describe("scene bodies", () => {
  it("names bodies by multibody or body", () => {
    expect(bodiesNamed(doc, ["robot/0", "obstacle/1"])).toEqual([0, 1, 3]);
    expect(bodiesNamed(doc, ["robot/0/1"])).toEqual([1]);
    expect(bodiesNamed(doc, ["boundary"])).toEqual([]);
  });

  it("finds multibodies and the robots' standing configurations", () => {
    expect(robotMultibody(doc, 0)?.index).toBe(0);
    expect(multibodyOfBody(doc, 3)?.index).toBe(2);
    expect(standingConfigs(doc)).toEqual({ "0": [[1, 2]] });
  });
});

describe("deletionShiftsPath", () => {
  const document = (obstacles: number[] | null) =>
    ({
      multibodies: [
        { index: 0, robot: 0, obstacle: null },
        { index: 1, robot: null, obstacle: 0 },
        { index: 2, robot: null, obstacle: 1 },
      ],
      path: obstacles === null ? null : { obstacles },
    }) as unknown as SceneDocument;

  it("is true for an obstacle the path moves and for those before it", () => {
    expect(deletionShiftsPath(document([1]), 1)).toBe(true);
    expect(deletionShiftsPath(document([1]), 2)).toBe(true);
    expect(deletionShiftsPath(document([0]), 2)).toBe(false);
    expect(deletionShiftsPath(document([1]), 0)).toBe(false); // a robot
    expect(deletionShiftsPath(document(null), 1)).toBe(false);
  });
});
