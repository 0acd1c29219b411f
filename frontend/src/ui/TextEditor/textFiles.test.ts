import { describe, expect, it } from "vitest";
import { copyPath, editableFiles, firstChoice, formatOf, newerRevision } from "./textFiles";

const files = [
  { path: "narrow.query", revision: 2 },
  { path: "meshes/plate.g", revision: 1 },
  { path: "narrow.env", revision: 5 },
  { path: "runs/Narrow.MAP", revision: 1 },
  { path: "ompl/maze.cfg", revision: 1 },
  { path: "notes.txt", revision: 1 },
];

describe("formats", () => {
  it("follow the extension, in any case", () => {
    expect(formatOf("a/b/narrow.env")).toBe("env");
    expect(formatOf("arm.robot")).toBe("env");
    expect(formatOf("runs/Narrow.MAP")).toBe("map");
    expect(formatOf("x.cfgmap")).toBe("map");
    expect(formatOf("x.path")).toBe("path");
    expect(formatOf("x.query")).toBe("query");
    expect(formatOf("maze.cfg")).toBe("cfg");
  });

  it("are none for meshes, other files and names without an extension", () => {
    for (const path of ["plate.g", "robot.obj", "notes.txt", "env", ".env", "dir.env/readme"]) {
      expect(formatOf(path)).toBeNull();
    }
  });
});

it("lists the editable files by path", () => {
  expect(editableFiles(files).map((file) => file.path)).toEqual([
    "narrow.env",
    "narrow.query",
    "ompl/maze.cfg",
    "runs/Narrow.MAP",
  ]);
  expect(files[0].path).toBe("narrow.query");
});

it("opens the file asked for if it can, else the first", () => {
  expect(firstChoice(files, "narrow.query")).toBe("narrow.query");
  expect(firstChoice(files, "meshes/plate.g")).toBe("narrow.env");
  expect(firstChoice(files, null)).toBe("narrow.env");
  expect(firstChoice([], "narrow.env")).toBeNull();
});

it("tells of a newer revision of the open file", () => {
  expect(newerRevision(files, "narrow.env", 4)).toBe(5);
  expect(newerRevision(files, "narrow.env", 5)).toBeNull();
  expect(newerRevision(files, "gone.env", 1)).toBeNull();
});

it("names a copy that no file has", () => {
  expect(copyPath("narrow.env", files)).toBe("narrow-1.env");
  const taken = [...files, { path: "narrow-1.query", revision: 1 }];
  expect(copyPath("narrow.query", taken)).toBe("narrow-2.query");
  expect(copyPath("runs.d/roadmap", files)).toBe("runs.d/roadmap-1");
});
