import { describe, expect, it } from "vitest";
import type { AppliedEdit, EditRequest } from "@vizmo/shared-schema";
import { addNodes, removeNodes } from "./commands";
import { EditSession } from "./session";

/** A server that applies put_nodes/remove_nodes to a set of ids and answers as the API does. */
function fakeServer() {
  const ids = new Set<number>([0, 1]);
  const sent: EditRequest[] = [];
  const send = (_workspace: string, request: EditRequest): Promise<AppliedEdit> => {
    sent.push(request);
    const edit = request.edit;
    const base = { id: request.id, connection: null, env: request.env, file: request.file };
    const common = { ...base, label: request.label ?? "", revision: 1, version: sent.length };
    if (edit.op === "put_nodes") {
      const added = edit.ids ?? [Math.max(...ids) + 1];
      added.forEach((i) => ids.add(i));
      return Promise.resolve({
        ...common,
        edit: { ...edit, ids: added },
        inverse: { op: "remove_nodes", ids: added },
        invalid_nodes: [],
      });
    }
    if (edit.op === "remove_nodes") {
      edit.ids.forEach((i) => ids.delete(i));
      return Promise.resolve({
        ...common,
        edit,
        inverse: { op: "put_nodes", ids: edit.ids, configs: [[0]], info: null },
        invalid_nodes: [],
      });
    }
    return Promise.reject(new Error(`unexpected ${edit.op}`));
  };
  return { ids, sent, send };
}

describe("EditSession", () => {
  it("undoes and redoes through the inverses the server gives", async () => {
    const server = fakeServer();
    const session = new EditSession("w", server.send);
    const applied = await session.run(addNodes("a.map", [[0]]), "a.env");
    expect(applied.edit).toMatchObject({ op: "put_nodes", ids: [2] });
    expect(session.isOwn(applied)).toBe(true);
    expect([...server.ids]).toEqual([0, 1, 2]);
    await session.undo();
    expect([...server.ids]).toEqual([0, 1]);
    expect(session.history.canRedo()).toBe(true);
    await session.redo();
    expect([...server.ids]).toEqual([0, 1, 2]);
    expect(server.sent.map((r) => r.label)).toEqual([
      "add a node",
      "undo add a node",
      "redo add a node",
    ]);
  });

  it("takes quick undos one after the other", async () => {
    const server = fakeServer();
    const session = new EditSession("w", server.send);
    await session.run(removeNodes("a.map", [0]), "a.env");
    await session.run(removeNodes("a.map", [1]), "a.env");
    await Promise.all([session.undo(), session.undo(), session.undo()]);
    expect([...server.ids].sort()).toEqual([0, 1]);
    expect(session.history.canUndo()).toBe(false);
    expect(session.history.redoStack).toHaveLength(2);
  });

  it("keeps the history as it was when the server refuses an edit", async () => {
    const server = fakeServer();
    const session = new EditSession("w", server.send);
    await session.run(addNodes("a.map", [[0]]), "a.env");
    const refused = session.run(
      { label: "x", file: "a.map", edit: { op: "remove_query", index: 0 } },
      "a.env",
    );
    await expect(refused).rejects.toThrow(/unexpected remove_query/);
    expect(session.history.undoStack).toHaveLength(1);
    await session.undo();
    expect(session.history.canUndo()).toBe(false);
  });

  it("drops an undo the server refuses, so the ones below it can go on", async () => {
    const failing = new EditSession("w", () => Promise.reject(new Error("no longer fits")));
    failing.history.record(
      {
        id: "x",
        connection: null,
        env: "a.env",
        file: "a.map",
        label: "",
        edit: { op: "remove_nodes", ids: [1] },
        inverse: { op: "remove_query", index: 0 },
        revision: 1,
        version: 1,
        invalid_nodes: [],
      },
      "do",
      "odd",
    );
    await expect(failing.undo()).rejects.toThrow(/no longer fits/);
    expect(failing.history.canUndo()).toBe(false);
  });

  it("forgets a file's edits when its draft is dropped", async () => {
    const server = fakeServer();
    const session = new EditSession("w", server.send);
    await session.run(addNodes("a.map", [[0]]), "a.env");
    session.forget("a.map");
    expect(await session.undo()).toBeNull();
  });
});
