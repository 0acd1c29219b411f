import { describe, expect, it } from "vitest";
import type { LoadedScene } from "../../api/workspace";
import { presentList, selectionWords } from "./presence";

const scene = {
  document: {
    bodies: [{ multibody: 1 }],
    multibodies: [
      { index: 0, robot: 0, label: null },
      { index: 1, robot: null, label: "table" },
    ],
  },
  roadmapConfigs: { ids: Uint32Array.of(10, 20) },
  roadmap: { edges: Uint32Array.of(0, 1) },
} as unknown as LoadedScene;

describe("presence", () => {
  it("says what is selected by its id, not its row", () => {
    expect(selectionWords({ kind: "node", row: 1 }, scene)).toBe("node 20");
    expect(selectionWords({ kind: "edge", row: 0 }, scene)).toBe("edge 10–20");
    expect(selectionWords({ kind: "body", index: 0 }, scene)).toBe("table");
    expect(selectionWords({ kind: "multibody", index: 0 }, scene)).toBe("robot 0");
    expect(selectionWords({ kind: "scene" }, scene)).toBeNull();
  });

  it("lists the people here with their selections", () => {
    const users = [
      { user_id: 1, username: "ann", connections: 1 },
      { user_id: 2, username: "bob", connections: 2 },
    ];
    expect(presentList(users, new Map([["bob", "node 3"]]))).toEqual([
      { username: "ann", selection: null },
      { username: "bob", selection: "node 3" },
    ]);
  });
});
