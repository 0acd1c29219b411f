/**
 * The page's editing state: this user's EditSession (commands, undo history), the environment
 * model that obstacle edits start from, the log of everyone's edits, the roadmap nodes edits
 * reported in collision, and saving (with the conflict a stale save meets).
 */
import { useCallback, useEffect, useMemo, useRef, useState } from "react";
import type { AppliedEdit, EventMessage } from "@vizmo/shared-schema";
import { discardEdits, getEnvironment, saveEdits, type EnvironmentModel } from "../../api/edits";
import { ApiError, errorText } from "../../api/http";
import type { LoadedScene } from "../../api/workspace";
import type { Command } from "../../edit/commands";
import { markedAfter } from "../../edit/marks";
import { EditSession } from "../../edit/session";

export interface EditLogEntry {
  key: number;
  label: string;
  actor: string | null;
  own: boolean;
  file: string;
}

/** A save refused because the file changed meanwhile: reload, or save under another name. */
export interface Conflict {
  path: string;
  message: string;
}

export interface SaveChoice {
  saveAs?: string;
  variant: "own" | "current";
  /** A roadmap's components to write (into `saveAs`), numbered as the scene shows them. */
  components?: number[];
}

export interface Editing {
  canEdit: boolean;
  session: EditSession;
  environment: EnvironmentModel | null;
  /** Applies a command; null when the server refused it (the error is shown). */
  run: (command: Command) => Promise<AppliedEdit | null>;
  undo: () => void;
  redo: () => void;
  log: EditLogEntry[];
  /** Roadmap node ids (per map file) that edits put where the robot collides. */
  invalidNodes: ReadonlyMap<string, ReadonlySet<number>>;
  /** Bumped whenever the history changes (for panels that show it). */
  revision: number;
  save: (path: string, choice: SaveChoice) => Promise<boolean>;
  discard: (path: string) => Promise<void>;
  conflict: Conflict | null;
  clearConflict: () => void;
  /** Takes the workspace's events (scene_edit, draft_discarded) for the log and the marks. */
  onEvent: (event: EventMessage) => void;
}

const LOG_KEPT = 100;

export function useEditing(
  workspace: string,
  scene: LoadedScene | null,
  canEdit: boolean,
  onError: (message: string) => void,
): Editing {
  const session = useMemo(() => new EditSession(workspace), [workspace]);
  const [revision, setRevision] = useState(0);
  /** The environment model, with the scene version it was fetched for. */
  const [model, setModel] = useState<{ version: string; model: EnvironmentModel } | null>(null);
  const [log, setLog] = useState<EditLogEntry[]>([]);
  const [invalidNodes, setInvalidNodes] = useState<Map<string, Set<number>>>(new Map());
  const [conflict, setConflict] = useState<Conflict | null>(null);
  const error = useRef(onError);
  error.current = onError;

  useEffect(() => {
    session.onChange = () => setRevision((r) => r + 1);
    return () => {
      session.onChange = null;
    };
  }, [session]);

  // The environment model of the scene as drawn (its drafts included), what edits start from.
  useEffect(() => {
    if (!canEdit || scene === null) return;
    const abort = new AbortController();
    const version = scene.version;
    getEnvironment(workspace, scene.files.env, abort.signal).then(
      (fetched) => !abort.signal.aborted && setModel({ version, model: fetched }),
      (e: unknown) => !abort.signal.aborted && error.current(errorText(e)),
    );
    return () => abort.abort();
  }, [workspace, scene, canEdit]);
  // Only the model of the scene shown: edits built from an older one would undo newer edits.
  const environment = model !== null && model.version === scene?.version ? model.model : null;

  const env = scene?.files.env ?? null;
  const run = useCallback(
    async (command: Command) => {
      if (env === null) return null;
      try {
        return await session.run(command, env);
      } catch (e) {
        error.current(errorText(e));
        return null;
      }
    },
    [session, env],
  );
  const undo = useCallback(() => {
    session.undo().catch((e: unknown) => error.current(`Undo: ${errorText(e)}`));
  }, [session]);
  const redo = useCallback(() => {
    session.redo().catch((e: unknown) => error.current(`Redo: ${errorText(e)}`));
  }, [session]);

  const onEvent = useCallback(
    (event: EventMessage) => {
      if (event.kind === "scene_edit") {
        const applied = event.payload as unknown as AppliedEdit;
        const entry = {
          key: event.id,
          label: applied.label,
          actor: event.actor,
          own: session.isOwn(applied),
          file: applied.file,
        };
        setLog((old) => [entry, ...old].slice(0, LOG_KEPT));
        setInvalidNodes((old) =>
          new Map(old).set(applied.file, markedAfter(old.get(applied.file) ?? new Set(), applied)),
        );
      } else if (event.kind === "draft_discarded") {
        const { path } = event.payload as { path: string };
        session.forget(path);
        setInvalidNodes((old) => {
          const next = new Map(old);
          next.delete(path);
          return next;
        });
      }
    },
    [session],
  );

  const save = useCallback(
    async (path: string, choice: SaveChoice) => {
      if (scene === null) return false;
      const state = scene.states.find((s) => s.path === path);
      try {
        await saveEdits(workspace, {
          path,
          env: scene.files.env,
          revision: state?.revision ?? 0,
          save_as: choice.saveAs ?? null,
          variant: choice.variant,
          components: choice.components ?? null,
          message: "",
        });
        return true;
      } catch (e) {
        if (e instanceof ApiError && e.status === 409) setConflict({ path, message: e.message });
        else error.current(errorText(e));
        return false;
      }
    },
    [workspace, scene],
  );

  const discard = useCallback(
    async (path: string) => {
      try {
        await discardEdits(workspace, path);
      } catch (e) {
        error.current(errorText(e));
      }
    },
    [workspace],
  );

  // Ctrl+Z undoes, Ctrl+Shift+Z (or Ctrl+Y) redoes; not while typing in a field.
  useEffect(() => {
    if (!canEdit) return;
    const onKey = (event: KeyboardEvent) => {
      const target = event.target as HTMLElement | null;
      if (target?.closest("input, textarea, select, [contenteditable=true], .cm-editor")) return;
      if (!(event.ctrlKey || event.metaKey)) return;
      const key = event.key.toLowerCase();
      if (key === "z" && !event.shiftKey) undo();
      else if ((key === "z" && event.shiftKey) || key === "y") redo();
      else return;
      event.preventDefault();
    };
    window.addEventListener("keydown", onKey);
    return () => window.removeEventListener("keydown", onKey);
  }, [canEdit, undo, redo]);

  return {
    canEdit,
    session,
    environment,
    run,
    undo,
    redo,
    log,
    invalidNodes,
    revision,
    save,
    discard,
    conflict,
    clearConflict: () => setConflict(null),
    onEvent,
  };
}
