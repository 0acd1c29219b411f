/** The scene document's bodies by what edits and checks name: a collision name ("robot/0",
 * "obstacle/2" or a body of one, "robot/0/3"), a robot index, a multibody index. */
import type { SceneDocument, SceneMultiBody } from "@vizmo/shared-schema";

/** Body indices of the parts named (a multibody's name stands for all its bodies). */
export function bodiesNamed(document: SceneDocument, names: Iterable<string>): number[] {
  const wanted = new Set(names);
  const out: number[] = [];
  document.bodies.forEach((body, i) => {
    const parent = body.name.split("/").slice(0, 2).join("/");
    if (wanted.has(body.name) || wanted.has(parent)) out.push(i);
  });
  return out;
}

export function robotMultibody(document: SceneDocument, robot: number): SceneMultiBody | null {
  return document.multibodies.find((m) => m.robot === robot) ?? null;
}

export function multibodyOfBody(document: SceneDocument, body: number): SceneMultiBody | null {
  const index = document.bodies[body]?.multibody;
  return index === undefined ? null : (document.multibodies[index] ?? null);
}

/** The robots' configurations as the scene stands them (their `configuration`). */
export function standingConfigs(document: SceneDocument): Record<string, number[][]> {
  const out: Record<string, number[][]> = {};
  for (const m of document.multibodies)
    if (m.robot !== null && m.configuration) out[String(m.robot)] = [m.configuration];
  return out;
}

/** Whether deleting multibody `index` would break the path shown: a path names the obstacles
 * it moves by their order, so it moves this obstacle or one after it. */
export function deletionShiftsPath(document: SceneDocument, index: number): boolean {
  const obstacle = document.multibodies[index]?.obstacle;
  if (obstacle === null || obstacle === undefined) return false;
  return document.path?.obstacles.some((k) => k >= obstacle) ?? false;
}
