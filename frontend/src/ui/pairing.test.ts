import { describe, expect, it } from "vitest";
import { baseName, pairedWith, roleOf, sceneChoices } from "./pairing";

describe("pairing", () => {
  it("names roles by extension", () => {
    expect(roleOf("a/b.ENV")).toBe("env");
    expect(roleOf("x.graphml")).toBe("map");
    expect(roleOf("mesh.g")).toBeNull();
    expect(roleOf(".env")).toBeNull();
    expect(baseName("maze/maze.env")).toBe("maze/maze");
  });

  it("sorts files into roles", () => {
    const choices = sceneChoices(["b.path", "a.env", "m.g", "a.query", "a.map"]);
    expect(choices).toEqual({
      env: ["a.env"],
      map: ["a.map"],
      path: ["b.path"],
      query: ["a.query"],
    });
  });

  it("pairs by base name first, then the only file of a role in the folder", () => {
    const files = ["p/narrow.env", "p/narrow.map", "p/run.path", "p/other.query", "p/second.query"];
    expect(pairedWith("p/narrow.env", files)).toEqual({
      env: "p/narrow.env",
      map: "p/narrow.map",
      path: "p/run.path",
      query: null,
    });
  });

  it("does not pair across folders", () => {
    expect(pairedWith("a/x.env", ["a/x.env", "b/y.map"]).map).toBeNull();
  });
});
