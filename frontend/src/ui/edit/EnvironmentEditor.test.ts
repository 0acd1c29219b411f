import { describe, expect, it } from "vitest";
import { meshFiles, relativeTo, withFace } from "./EnvironmentEditor";

describe("environment editing", () => {
  it("names meshes relative to the environment's folder", () => {
    expect(relativeTo("narrow.env", "plate.g")).toBe("plate.g");
    expect(relativeTo("envs/a.env", "envs/meshes/box.obj")).toBe("meshes/box.obj");
    expect(relativeTo("envs/a.env", "shared/box.g")).toBe("../shared/box.g");
  });

  it("moves one face of the box, never past the opposite one", () => {
    const box: [number, number][] = [
      [-1, 1],
      [-2, 2],
    ];
    expect(withFace(box, { axis: 1, end: 1 }, 5)).toEqual([
      [-1, 1],
      [-2, 5],
    ]);
    expect(withFace(box, { axis: 0, end: 0 }, 1)).toBeNull();
  });

  it("offers the mesh files only", () => {
    expect(meshFiles(["a.env", "b.G", "c.stl", "d.map"])).toEqual(["b.G", "c.stl"]);
  });
});
