/** Which workspace files the text editor opens, and in which format it colors them. */

/** The text formats: PMPL environments (and open-ppl robots), roadmaps, paths, queries, and
 * OMPL.app problems (INI). */
export type TextFormat = "env" | "map" | "path" | "query" | "cfg";

/** The extensions the backend's check-text route reads, with their format. */
const FORMATS: Record<string, TextFormat> = {
  ".env": "env",
  ".robot": "env",
  ".map": "map",
  ".cfgmap": "map",
  ".path": "path",
  ".query": "query",
  ".cfg": "cfg",
};

export function formatOf(path: string): TextFormat | null {
  const name = path.slice(path.lastIndexOf("/") + 1);
  const dot = name.lastIndexOf(".");
  if (dot <= 0) return null;
  return FORMATS[name.slice(dot).toLowerCase()] ?? null;
}

export interface WorkspaceFile {
  path: string;
  revision: number;
}

/** The files of these formats, by path. */
export function editableFiles<T extends WorkspaceFile>(files: readonly T[]): T[] {
  return files
    .filter((file) => formatOf(file.path) !== null)
    .sort((a, b) => a.path.localeCompare(b.path));
}

/** The file to open first: the one asked for if the editor can open it, else the first. */
export function firstChoice(files: readonly WorkspaceFile[], wanted: string | null): string | null {
  const editable = editableFiles(files);
  const asked = editable.find((file) => file.path === wanted);
  return (asked ?? editable[0])?.path ?? null;
}

/** Whether `files` hold a newer revision of `path` than `revision` (someone saved it). */
export function newerRevision(
  files: readonly WorkspaceFile[],
  path: string,
  revision: number,
): number | null {
  const head = files.find((file) => file.path === path);
  return head !== undefined && head.revision > revision ? head.revision : null;
}

/** A name for saving a copy of `path` that no file has: `narrow-1.env`, `narrow-2.env`, ... */
export function copyPath(path: string, files: readonly WorkspaceFile[]): string {
  const taken = new Set(files.map((file) => file.path));
  const slash = path.lastIndexOf("/") + 1;
  const dot = path.lastIndexOf(".");
  const cut = dot > slash ? dot : path.length;
  for (let n = 1; ; n++) {
    const candidate = `${path.slice(0, cut)}-${n}${path.slice(cut)}`;
    if (!taken.has(candidate)) return candidate;
  }
}

/** Characters of text the editor opens: more would make every check post megabytes. */
export const MAX_TEXT_LENGTH = 16 * 1024 * 1024;
