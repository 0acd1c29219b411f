import { describe, expect, it } from "vitest";
import type { LoadedScene } from "../api/workspace";
import { remapSelection } from "./remapSelection";

const scene = (ids: number[], edges: number[], bodies = 3) =>
  ({
    document: {
      multibodies: [{}, {}],
      bodies: new Array(bodies).fill({}),
      queries: [{}],
      roadmap: { components: 1 },
    },
    roadmapConfigs: { ids: Uint32Array.from(ids) },
    roadmap: { edges: Uint32Array.from(edges) },
  }) as unknown as LoadedScene;

describe("remapSelection", () => {
  const before = scene([10, 11, 12], [0, 1, 1, 2]);
  // Node 10 deleted: the others move up a row, and so do their edges.
  const after = scene([11, 12], [0, 1]);

  it("finds nodes and edges again by their ids", () => {
    expect(remapSelection({ kind: "node", row: 2 }, before, after)).toEqual({
      kind: "node",
      row: 1,
    });
    expect(remapSelection({ kind: "nodes", rows: [0, 1, 2] }, before, after)).toEqual({
      kind: "nodes",
      rows: [0, 1],
    });
    expect(remapSelection({ kind: "edge", row: 1 }, before, after)).toEqual({
      kind: "edge",
      row: 0,
    });
  });

  it("drops what is gone", () => {
    expect(remapSelection({ kind: "node", row: 0 }, before, after)).toEqual({ kind: "scene" });
    expect(remapSelection({ kind: "edge", row: 0 }, before, after)).toEqual({ kind: "scene" });
    expect(remapSelection({ kind: "body", index: 2 }, before, scene([], [], 2))).toEqual({
      kind: "scene",
    });
    expect(remapSelection({ kind: "path" }, before, after)).toEqual({ kind: "path" });
  });
});
