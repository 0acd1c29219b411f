import { describe, expect, it } from "vitest";
import type { MeshBuffer } from "../api/buffers";
import { scaledMesh, scaledName } from "./scaleMesh";

const triangle: MeshBuffer = {
  positions: Float32Array.of(0, 0, 0, 1, 0, 0, 0, 1, 1),
  indices: Uint32Array.of(0, 1, 2),
};

describe("scaling a mesh", () => {
  it("scales each axis by its factor and keeps the winding", () => {
    const scaled = scaledMesh(triangle, [2, 3, 4]);
    expect(scaled.vertices).toEqual([0, 0, 0, 2, 0, 0, 0, 3, 4]);
    expect(scaled.triangles).toEqual([0, 1, 2]);
  });

  it("winds a mirrored mesh back outward", () => {
    expect(scaledMesh(triangle, [-1, 1, 1]).triangles).toEqual([0, 2, 1]);
    expect(scaledMesh(triangle, [-1, -1, 1]).triangles).toEqual([0, 1, 2]);
  });

  it("names the copy by its factors, free of the files there", () => {
    expect(scaledName("meshes/plate.g", [1, 3, 1], [])).toBe("meshes/plate-x1-3-1.g");
    expect(scaledName("plate.obj", [0.5, 0.5, 0.5], ["plate-x0.5-0.5-0.5.g"])).toBe(
      "plate-x0.5-0.5-0.5-2.g",
    );
  });
});
