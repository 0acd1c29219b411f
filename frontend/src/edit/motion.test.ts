import { describe, expect, it } from "vitest";
import { keyedMotion, motionKeys, poseAt, unkeyedMotion } from "./motion";

const close = (got: number[][], want: number[][]) => {
  expect(got.length).toBe(want.length);
  got.forEach((row, f) => row.forEach((v, k) => expect(v).toBeCloseTo(want[f]![k]!, 9)));
};

describe("a moving obstacle's motion by keys", () => {
  it("starts at rest on frame 0 and goes in a line to the first key", () => {
    const motion = keyedMotion([], 4, [4, 8], [0, 0]);
    close(motion, [
      [0, 0],
      [1, 2],
      [2, 4],
      [3, 6],
      [4, 8],
    ]);
    expect(motionKeys(motion)).toEqual([0, 4]);
  });

  it("keys between two keys bend the motion there and leave the others", () => {
    const line = keyedMotion([], 4, [4, 0], [0, 0]);
    const bent = keyedMotion(line, 2, [2, 2], [9, 9]);
    close(bent, [
      [0, 0],
      [1, 1],
      [2, 2],
      [3, 1],
      [4, 0],
    ]);
    expect(motionKeys(bent)).toEqual([0, 2, 4]);
    const longer = keyedMotion(bent, 6, [4, 2], [9, 9]);
    expect(longer.length).toBe(7);
    close(longer.slice(4), [
      [4, 0],
      [4, 1],
      [4, 2],
    ]);
  });

  it("a key taken away joins its neighbours; the last key gone shortens it", () => {
    const bent = keyedMotion(keyedMotion([], 4, [4, 0], [0, 0]), 2, [2, 2], [0, 0]);
    close(unkeyedMotion(bent, 2), keyedMotion([], 4, [4, 0], [0, 0]));
    close(unkeyedMotion(bent, 4), bent.slice(0, 3));
    expect(unkeyedMotion([[1, 1]], 0)).toEqual([]);
    expect(unkeyedMotion(bent, 3)).toEqual(bent); // not a key: nothing to take away
  });

  it("holds the last pose after the motion ends", () => {
    expect(poseAt([[0], [1]], 7)).toEqual([1]);
    expect(poseAt([], 0)).toBeUndefined();
  });
});
