/** Body matrices of one robot at many configurations, by the backend's kinematics (the one
 * place kinematics lives), keyed by the scene document's body indices. */
import type { SceneDocument } from "@vizmo/shared-schema";
import { kinematics } from "./workspace";

/** Scene body index -> (configs, 16) column-major matrices. */
export type BodyPoses = Map<number, Float32Array>;

export async function robotPoses(
  workspace: string,
  env: string,
  document: SceneDocument,
  robot: number,
  configs: number[][],
): Promise<BodyPoses> {
  const bodyIndex = new Map(document.bodies.map((body, i) => [body.name, i]));
  const posed = await kinematics(workspace, env, { [robot]: configs });
  const out: BodyPoses = new Map();
  posed.bodies.forEach((name, b) => {
    const index = bodyIndex.get(name);
    if (index === undefined) return;
    const matrices = new Float32Array(16 * configs.length);
    posed.matrices.forEach((perBody, k) => matrices.set(perBody[b]!, 16 * k));
    out.set(index, matrices);
  });
  return out;
}
