import { describe, expect, it } from "vitest";
import type { AppliedEdit, Edit } from "@vizmo/shared-schema";
import { markedAfter, rowValidity } from "./marks";

const applied = (edit: Edit, invalid: number[] = []): AppliedEdit => ({
  id: "e",
  connection: null,
  env: "a.env",
  file: "a.map",
  label: "",
  edit,
  inverse: edit,
  revision: 1,
  version: 1,
  invalid_nodes: invalid,
});

describe("marks", () => {
  it("marks nodes put in collision and unmarks those moved free or removed", () => {
    let marked = markedAfter(
      new Set(),
      applied({ op: "put_nodes", ids: [4, 5], configs: [], info: null }, [5]),
    );
    expect([...marked]).toEqual([5]);
    marked = markedAfter(marked, applied({ op: "put_nodes", ids: [5], configs: [], info: null }));
    expect([...marked]).toEqual([]);
    marked = markedAfter(
      new Set([1, 2]),
      applied({ op: "batch", edits: [{ op: "remove_nodes", ids: [2] }] }),
    );
    expect([...marked]).toEqual([1]);
  });

  it("turns marks into row validity", () => {
    expect(Array.from(rowValidity(Uint32Array.of(7, 3, 9), new Set([3])))).toEqual([1, 0, 1]);
  });
});
