import { describe, expect, it } from "vitest";
import { nearestEdge, nearestNode, nodesInRect, projectToScreen } from "./picking";

/** An orthographic view of z = 0: x, y in [-1, 1] map to the 100 x 100 pixel screen. */
const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

describe("picking", () => {
  const positions = Float32Array.of(-1, -1, 0, 1, 1, 0, 0.5, -0.5, 0);
  const screen = projectToScreen(positions, IDENTITY, 100, 100);

  it("projects to pixels, y down", () => {
    expect(Array.from(screen.xy)).toEqual([0, 100, 100, 0, 75, 75]);
  });

  it("finds the nearest node within the radius", () => {
    expect(nearestNode(screen, 73, 77, 5)).toBe(2);
    expect(nearestNode(screen, 50, 50, 5)).toBe(-1);
    expect(nearestNode(screen, 73, 77, 5, Uint32Array.of(0, 1))).toBe(-1);
  });

  it("finds the nodes inside a box dragged either way", () => {
    expect(nodesInRect(screen, { x: 60, y: 60, width: 30, height: 30 })).toEqual([2]);
    expect(nodesInRect(screen, { x: 100, y: 100, width: -100, height: -100 })).toEqual([0, 1, 2]);
    expect(nodesInRect(screen, { x: 0, y: 0, width: 100, height: 100 }, Uint32Array.of(1))).toEqual(
      [1],
    );
  });

  it("finds the nearest edge by distance to the segment", () => {
    const edges = Uint32Array.of(0, 1, 1, 2);
    expect(nearestEdge(screen, edges, 52, 50, 4)).toBe(0);
    expect(nearestEdge(screen, edges, 88, 38, 4)).toBe(1);
    expect(nearestEdge(screen, edges, 10, 10, 4)).toBe(-1);
    expect(nearestEdge(screen, edges, 52, 50, 4, (e) => e !== 0)).toBe(-1);
  });

  it("drops points behind the camera", () => {
    const behind = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1];
    const s = projectToScreen(positions, behind, 100, 100);
    expect(nearestNode(s, 0, 100, 50)).toBe(-1);
  });
});
