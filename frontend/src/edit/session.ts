/**
 * One user's editing of a workspace: commands sent one at a time (in the order given) to be
 * applied to their files' drafts, this user's undo history, and which announced edits are
 * this user's own. The server announces every applied edit over the workspace WebSocket to
 * everyone (this user too); the page reloads what it shows from the drafts then, so all see
 * the same scene in the order the server applied the edits.
 */
import type { AppliedEdit, Edit } from "@vizmo/shared-schema";
import { postEdit } from "../api/edits";
import type { Command } from "./commands";
import { EditHistory, type Step } from "./history";

/** Sends an edit request; the real one posts it to the API (tests give their own). */
export type EditSender = typeof postEdit;

/** A random id (crypto.randomUUID needs a secure context, which plain-http lab servers are not). */
export function newId(): string {
  const bytes = crypto.getRandomValues(new Uint8Array(12));
  return Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");
}

export class EditSession {
  readonly history = new EditHistory();
  /** Called after each change of the history (to redraw the panels). */
  onChange: (() => void) | null = null;
  private own = new Set<string>();
  private queue: Promise<unknown> = Promise.resolve();

  constructor(
    readonly workspace: string,
    private readonly sender: EditSender = postEdit,
  ) {}

  /** Applies a command; resolves with what the server applied (ids filled in). */
  run(command: Command, env: string): Promise<AppliedEdit> {
    return this.enqueue(() => ({ ...command, env, step: "do" as const }));
  }

  /** Undoes this user's last edit (null: nothing to undo). */
  undo(): Promise<AppliedEdit | null> {
    return this.enqueue(() => {
      const entry = this.history.nextUndo();
      return entry && { ...entry, edit: entry.inverse, step: "undo" as const };
    });
  }

  redo(): Promise<AppliedEdit | null> {
    return this.enqueue(() => {
      const entry = this.history.nextRedo();
      return entry && { ...entry, edit: entry.inverse, step: "redo" as const };
    });
  }

  /** Was this announced edit sent by this session? */
  isOwn(edit: AppliedEdit): boolean {
    return this.own.has(edit.id);
  }

  /** Forgets the history of a file whose unsaved edits were dropped. */
  forget(file: string): void {
    this.history.forget(file);
    this.onChange?.();
  }

  /** Runs the request `next` makes when the requests before it are done (an undo picks its
   * entry only then, so that two quick undos revert two edits). */
  private enqueue<T extends AppliedEdit | null>(
    next: () => { label: string; file: string; env: string; edit: Edit; step: Step } | null,
  ): Promise<T> {
    const done = this.queue.then(async () => {
      const request = next();
      if (request === null) return null;
      const id = newId();
      this.own.add(id);
      const label = request.step === "do" ? request.label : `${request.step} ${request.label}`;
      let applied: AppliedEdit;
      try {
        applied = await this.sender(this.workspace, {
          id,
          env: request.env,
          file: request.file,
          edit: request.edit,
          label,
        });
      } catch (error) {
        // An undo or redo the file no longer takes (others changed what it restores) is dropped.
        if (request.step !== "do") {
          this.history.drop(request.step);
          this.onChange?.();
        }
        throw error;
      }
      this.history.record(applied, request.step, request.label);
      this.onChange?.();
      return applied;
    });
    this.queue = done.catch(() => undefined);
    return done as Promise<T>;
  }
}
