import { describe, expect, it } from "vitest";
import { jointDofsOf } from "./EditPanel";

describe("a picked link", () => {
  it("points to the DOFs of the joint that moves it", () => {
    const joints = [{ child: 1 }, { child: 2 }, { child: 3 }];
    const dofs = ["x", "y", "rz", "j0", "j1.theta", "j1.alpha", "j2"].map((name) => ({ name }));
    expect(jointDofsOf(joints, dofs, 2)).toEqual(["j1.theta", "j1.alpha"]);
    expect(jointDofsOf(joints, dofs, 3)).toEqual(["j2"]);
    expect(jointDofsOf(joints, dofs, 0)).toEqual([]);
  });
});
