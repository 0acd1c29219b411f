/** The robot's body matrices at every waypoint of every query, one kinematics call per robot,
 * turned into the markers the scene draws. */
import type { SceneDocument } from "@vizmo/shared-schema";
import type { WaypointMarker } from "../scene/queries";
import { robotPoses } from "./poses";

export async function queryMarkers(
  workspace: string,
  env: string,
  document: SceneDocument,
): Promise<WaypointMarker[]> {
  const robots = new Set<number>();
  for (const query of document.queries)
    for (const robot of Object.keys(query.waypoints)) robots.add(Number(robot));
  const markers: WaypointMarker[] = [];
  for (const robot of [...robots].sort((a, b) => a - b)) {
    const owners: { query: number; index: number; count: number }[] = [];
    const configs: number[][] = [];
    document.queries.forEach((query, q) => {
      const waypoints = query.waypoints[String(robot)] ?? [];
      waypoints.forEach((config, index) => {
        owners.push({ query: q, index, count: waypoints.length });
        configs.push(config);
      });
    });
    if (configs.length === 0) continue;
    const poses = await robotPoses(workspace, env, document, robot, configs);
    owners.forEach((owner, k) => {
      const bodies = new Map<number, Float32Array>();
      for (const [body, matrices] of poses)
        bodies.set(body, matrices.subarray(16 * k, 16 * k + 16));
      markers.push({ ...owner, robot, bodies });
    });
  }
  return markers;
}
