import { describe, expect, it } from "vitest";
import { meshFiles, relativeTo } from "./EnvironmentEditor";

describe("environment editing", () => {
  it("names meshes relative to the environment's folder", () => {
    expect(relativeTo("narrow.env", "plate.g")).toBe("plate.g");
    expect(relativeTo("envs/a.env", "envs/meshes/box.obj")).toBe("meshes/box.obj");
    expect(relativeTo("envs/a.env", "shared/box.g")).toBe("../shared/box.g");
  });

  it("offers the mesh files only", () => {
    expect(meshFiles(["a.env", "b.G", "c.stl", "d.map"])).toEqual(["b.G", "c.stl"]);
  });
});
