/**
 * The undo history of one user's edits, as the three.js editor keeps its Commands: each entry
 * is an edit the server applied, with the edit that undoes it (which the server computed from
 * the draft as it was). Undoing sends that inverse as a new edit; the inverse the server returns
 * for it is the redo. Others' edits are not in it: each person undoes only their own. Entries are
 * plain JSON, so a history survives saves (the inverses are values, not deltas) and reloads.
 */
import type { AppliedEdit, Edit } from "@vizmo/shared-schema";

export interface HistoryEntry {
  label: string;
  env: string;
  file: string;
  /** The edit as applied. */
  edit: Edit;
  /** The edit that undoes it. */
  inverse: Edit;
}

export type Step = "do" | "undo" | "redo";

const KEPT = 200;

export class EditHistory {
  private done: HistoryEntry[] = [];
  private undone: HistoryEntry[] = [];

  get undoStack(): readonly HistoryEntry[] {
    return this.done;
  }

  get redoStack(): readonly HistoryEntry[] {
    return this.undone;
  }

  canUndo(): boolean {
    return this.done.length > 0;
  }

  canRedo(): boolean {
    return this.undone.length > 0;
  }

  /** The entry the next undo reverts (its `inverse` is what to send). */
  nextUndo(): HistoryEntry | null {
    return this.done.at(-1) ?? null;
  }

  /** The entry the next redo applies again (its `inverse` is what to send). */
  nextRedo(): HistoryEntry | null {
    return this.undone.at(-1) ?? null;
  }

  /** Records what the server applied for one step of this user's. */
  record(applied: AppliedEdit, step: Step, label: string): void {
    const entry: HistoryEntry = {
      label,
      env: applied.env,
      file: applied.file,
      edit: applied.edit,
      inverse: applied.inverse,
    };
    if (step === "do") {
      this.done.push(entry);
      this.undone = [];
      if (this.done.length > KEPT) this.done.shift();
    } else if (step === "undo") {
      this.done.pop();
      this.undone.push(entry);
    } else {
      this.undone.pop();
      this.done.push(entry);
    }
  }

  /** Forgets the next undo (or redo) entry: its edit no longer fits the file, so it would fail
   * again and block the entries below it. */
  drop(step: "undo" | "redo"): void {
    if (step === "undo") this.done.pop();
    else this.undone.pop();
  }

  /** Forgets the entries of a file whose draft was dropped (their inverses no longer fit). */
  forget(file: string): void {
    this.done = this.done.filter((e) => e.file !== file);
    this.undone = this.undone.filter((e) => e.file !== file);
  }
}
