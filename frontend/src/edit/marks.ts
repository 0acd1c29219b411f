/** Roadmap nodes marked in collision, kept up to date from the applied edits: nodes put (added
 * or moved) are marked as the server found them, nodes removed lose their mark. */
import type { AppliedEdit, Edit } from "@vizmo/shared-schema";

function steps(edit: Edit): Edit[] {
  return edit.op === "batch" ? edit.edits.flatMap(steps) : [edit];
}

export function markedAfter(marked: ReadonlySet<number>, applied: AppliedEdit): Set<number> {
  const next = new Set(marked);
  for (const step of steps(applied.edit)) {
    if (step.op === "put_nodes") (step.ids ?? []).forEach((id) => next.delete(id));
    if (step.op === "remove_nodes" || step.op === "merge_nodes")
      ("ids" in step ? step.ids : []).forEach((id) => next.delete(id));
  }
  (applied.invalid_nodes ?? []).forEach((id) => next.add(id));
  return next;
}

/** The marks as a per-row validity (1 valid, 0 marked) of the roadmap's rows by their ids. */
export function rowValidity(ids: Uint32Array, marked: ReadonlySet<number>): Uint8Array {
  const valid = new Uint8Array(ids.length).fill(1);
  ids.forEach((id, row) => {
    if (marked.has(id)) valid[row] = 0;
  });
  return valid;
}
