import { describe, expect, it } from "vitest";
import { ghostFrames, movingBodies } from "./path";

describe("path ghosts", () => {
  it("puts a ghost every k frames and on the last", () => {
    expect(ghostFrames(10, 4)).toEqual([0, 4, 8, 9]);
    expect(ghostFrames(9, 4)).toEqual([0, 4, 8]);
    expect(ghostFrames(3, 0)).toEqual([0, 1, 2]);
    expect(ghostFrames(0, 5)).toEqual([]);
  });

  it("finds the bodies that move", () => {
    // 2 frames, 2 bodies: body 0 moves in x, body 1 stands still.
    const still = [0, 0, 0, 0, 0, 0, 1];
    const poses = Float32Array.from([
      ...[0, 0, 0, 0, 0, 0, 1],
      ...still,
      ...[1, 0, 0, 0, 0, 0, 1],
      ...still,
    ]);
    expect(movingBodies({ frameCount: 2, bodyCount: 2, poses })).toEqual([0]);
  });
});
