import {
  BACKGROUND_COLOR,
  DEFAULT_COLORING,
  GOAL_COLOR,
  START_COLOR,
  WAYPOINT_COLOR,
} from "../scene/colors";
import type { ViewOptions } from "./viewState";

/** Roadmaps above this many nodes open with points instead of boxes (cheaper to draw). */
export const BOXES_UP_TO = 20000;

export function defaultOptions(nodes: number): ViewOptions {
  return {
    showBodies: true,
    showRoadmap: true,
    showNodes: true,
    showEdges: true,
    showPath: true,
    showQueries: true,
    showQueryLabels: true,
    showHud: true,
    nodeShape: nodes > BOXES_UP_TO ? "points" : "boxes",
    nodeSize: nodes > BOXES_UP_TO ? 3 : 1,
    coloring: DEFAULT_COLORING,
    visibleComponents: null,
    componentColors: new Map(),
    ghostEvery: 10,
    ghostFrom: [0.2, 0.6, 1],
    ghostTo: [1, 0.4, 0.2],
    background: BACKGROUND_COLOR,
    grid: true,
    axes: false,
    bounds: "file",
    bodyColoring: "file",
    startColor: START_COLOR,
    waypointColor: WAYPOINT_COLOR,
    goalColor: GOAL_COLOR,
  };
}
