/** Which workspace files a scene can show, and the pairing Vizmo did: choosing an environment
 * also opens the roadmap, path and query files of the same base name. */

export type SceneRole = "env" | "map" | "path" | "query";

const ROLE_BY_EXTENSION: Record<string, SceneRole> = {
  ".env": "env",
  ".urdf": "env",
  ".robot": "env",
  ".cfg": "env",
  ".xml": "env",
  ".map": "map",
  ".cfgmap": "map",
  ".graphml": "map",
  ".path": "path",
  ".query": "query",
};

export function extensionOf(path: string): string {
  const name = path.slice(path.lastIndexOf("/") + 1);
  const dot = name.lastIndexOf(".");
  return dot <= 0 ? "" : name.slice(dot).toLowerCase();
}

/** The path without its extension: "maze/maze.env" -> "maze/maze". */
export function baseName(path: string): string {
  const extension = extensionOf(path);
  return extension ? path.slice(0, path.length - extension.length) : path;
}

export function roleOf(path: string): SceneRole | null {
  return ROLE_BY_EXTENSION[extensionOf(path)] ?? null;
}

export type SceneChoices = Record<SceneRole, string[]>;

export function sceneChoices(paths: readonly string[]): SceneChoices {
  const out: SceneChoices = { env: [], map: [], path: [], query: [] };
  for (const path of [...paths].sort()) {
    const role = roleOf(path);
    if (role !== null) out[role].push(path);
  }
  return out;
}

export type Selection = Record<SceneRole, string | null>;

/** The files paired with an environment: of each other role, the file with the same base name,
 * else, when that role has only one file in the same folder, that file. */
export function pairedWith(env: string, paths: readonly string[]): Selection {
  const choices = sceneChoices(paths);
  const base = baseName(env);
  const folder = env.slice(0, env.lastIndexOf("/") + 1);
  const pick = (role: SceneRole): string | null => {
    const same = choices[role].find((path) => baseName(path) === base);
    if (same !== undefined) return same;
    const near = choices[role].filter(
      (path) => path.slice(0, path.lastIndexOf("/") + 1) === folder,
    );
    return near.length === 1 ? (near[0] ?? null) : null;
  };
  return { env, map: pick("map"), path: pick("path"), query: pick("query") };
}
