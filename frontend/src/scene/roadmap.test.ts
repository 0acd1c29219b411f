import { describe, expect, it } from "vitest";
import {
  flaggedEdges,
  flaggedNodes,
  pairsOf,
  polylineColors,
  straightEdges,
  strided,
  visibleEdgeIndex,
  visibleNodeIndex,
  visibleSegments,
} from "./roadmap";

const edges = Uint32Array.of(0, 1, 1, 2, 3, 4);
const components = Uint32Array.of(0, 0, 0, 1, 1);

describe("roadmap indices", () => {
  it("keeps every edge and node when all components show", () => {
    expect(visibleEdgeIndex(edges, components, null)).toBe(edges);
    expect(Array.from(visibleNodeIndex(components, null))).toEqual([0, 1, 2, 3, 4]);
  });

  it("drops the edges and nodes of hidden components", () => {
    const shown = Uint8Array.of(0, 1);
    expect(Array.from(visibleEdgeIndex(edges, components, shown))).toEqual([3, 4]);
    expect(Array.from(visibleNodeIndex(components, shown))).toEqual([3, 4]);
  });

  it("finds the pairs of edge rows and the flagged edges and nodes", () => {
    expect(Array.from(pairsOf(edges, [2, 0]))).toEqual([3, 4, 0, 1]);
    expect(Array.from(flaggedEdges(edges, Uint8Array.of(1, 0, 1)))).toEqual([1, 2]);
    expect(Array.from(flaggedNodes(Uint8Array.of(1, 0, 1, 1, 0)))).toEqual([1, 4]);
  });
});

describe("polylines through intermediates", () => {
  // Edge 1 (1 2) runs through two intermediate points, 5 and 6 after the 5 nodes.
  const intermediates = {
    pointCount: 2,
    segmentCount: 3,
    positions: new Float32Array(6),
    segments: Uint32Array.of(1, 5, 5, 6, 6, 2),
    edges: Uint32Array.of(1, 1, 1),
  };

  it("leaves the curved edges out of the straight ones", () => {
    expect(Array.from(straightEdges(edges, Uint32Array.of(1)))).toEqual([0, 1, 3, 4]);
    expect(straightEdges(edges, null)).toBe(edges);
  });

  it("colors the intermediate points as the edge's first node", () => {
    const colors = Float32Array.from({ length: 15 }, (_, i) => i);
    const out = polylineColors(colors, edges, intermediates);
    expect(Array.from(out.subarray(15))).toEqual([3, 4, 5, 3, 4, 5]);
  });

  it("hides the segments of hidden components", () => {
    expect(visibleSegments(intermediates, edges, components, Uint8Array.of(0, 1)).length).toBe(0);
    expect(visibleSegments(intermediates, edges, components, null)).toBe(intermediates.segments);
  });
});

describe("samples while moving", () => {
  it("keeps every k-th item, at most the limit", () => {
    const pairs = Uint32Array.from({ length: 20 }, (_, i) => i);
    expect(Array.from(strided(pairs, 2, 4)!)).toEqual([0, 1, 6, 7, 12, 13, 18, 19]);
    expect(strided(pairs, 2, 10)).toBeNull();
    expect(strided(Uint32Array.of(5, 6, 7), 1, 2)!.length).toBe(2);
  });
});
