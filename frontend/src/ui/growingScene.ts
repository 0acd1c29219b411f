/** A running planner job's roadmap shown in the scene it plans in: the scene with the job's
 * newest roadmap buffer in place of its own (no configurations or intermediates yet). */
import type { RoadmapBuffer } from "../api/buffers";
import type { LoadedScene } from "../api/workspace";

export function growingScene(scene: LoadedScene, roadmap: RoadmapBuffer): LoadedScene {
  let components = 0;
  for (const c of roadmap.components) components = Math.max(components, c + 1);
  const sizes = new Array<number>(components).fill(0);
  for (const c of roadmap.components) sizes[c]! += 1;
  const robot = scene.document.roadmap?.robot ?? 0;
  return {
    ...scene,
    document: {
      ...scene.document,
      roadmap: {
        robot,
        nodes: roadmap.nodeCount,
        edges: roadmap.edgeCount,
        components,
        component_sizes: sizes.sort((a, b) => b - a),
        path_nodes: [],
        path_sequence: [],
        path_edges: [],
      },
    },
    roadmap,
    roadmapConfigs: null,
    intermediates: null,
  };
}
