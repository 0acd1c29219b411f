/** The read-only test hook (design.md): `window.__vizmoTest()` returns counts of what the view
 * on screen draws, so browser tests can check the scene without reading pixels alone. */
import type { ViewStats } from "./viewer";

export interface TestReport extends ViewStats {
  /** Milliseconds since navigation start at each step of opening the scene. */
  timings: Record<string, number>;
  /** Bytes of binary buffers fetched for the scene. */
  bufferBytes: number;
  /** The last movie recorded: its frame count, size and MIME type. */
  movie: { frames: number; bytes: number; type: string } | null;
  error: string | null;
  /** With `{ nodes: [rows] }`: where those roadmap nodes are on the view (CSS pixels). */
  nodesOnScreen: [number, number][];
  /** With `{ bodies: [indices] }`: where those bodies are (world). */
  bodyPositions: [number, number, number][];
  /** Where the gizmo's centre is on the view (CSS pixels), if it is on something. */
  gizmoAt: [number, number] | null;
  /** The screen directions of the world's x, y and z at the gizmo. */
  gizmoDirections: [number, number][];
  /** The C-space plot while it is open: its counts, and where the asked-for nodes are on it. */
  cspace: {
    nodes: number;
    edges: number;
    drawnEdges: number;
    nodesOnPlot: ([number, number] | null)[];
  } | null;
}

export interface TestQuery {
  nodes?: number[];
  bodies?: number[];
}

type Source = (query: TestQuery) => TestReport;

declare global {
  interface Window {
    __vizmoTest?: (query?: TestQuery) => TestReport;
  }
}

export function installTestHook(source: Source): () => void {
  const hook = (query: TestQuery = {}) => structuredClone(source(query));
  window.__vizmoTest = hook;
  return () => {
    if (window.__vizmoTest === hook) delete window.__vizmoTest;
  };
}
