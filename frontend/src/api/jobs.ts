/** Planner jobs: the catalog of planners and samplers, starting, following and cancelling a job,
 * and the roadmap of a running job; typed by the shared schema. */
import type { EventPayload, Schema } from "@vizmo/shared-schema";
import { parseRoadmap, type RoadmapBuffer } from "./buffers";
import { API, ApiError, getBuffer, getJson, sendJson } from "./http";

export type Catalog = Schema<"Catalog">;
export type PlannerInfo = Schema<"PlannerOut">;
export type SamplerInfo = Schema<"SamplerOut">;
export type Job = Schema<"JobOut">;
export type JobCreate = Schema<"JobCreate">;
export type PlanRequest = Schema<"PlanRequest">;
/** The body of POST /jobs as sent: what the request leaves out, the backend's defaults fill in
 * (the generated PlanRequest, a response's shape, has every defaulted field). */
export type JobStart = Omit<JobCreate, "request"> & {
  request: Partial<PlanRequest> & Pick<PlanRequest, "planner">;
};
export type JobState = Schema<"JobState">;
export type JobProgress = Schema<"JobProgressValues">;
export type JobFileRef = Schema<"JobFileRef">;
export type JobProgressed = EventPayload<"job_progress">;
export type JobFinished = EventPayload<"job_finished">;

/** The WebSocket events of jobs, with their payloads. */
export type JobEvent =
  { kind: "job_progress"; payload: JobProgressed } | { kind: "job_finished"; payload: JobFinished };
export type JobEventKind = JobEvent["kind"];

/** Where a component hears the workspace's job events: the page feeds it from its WebSocket
 * (see {@link jobEventHub}); `subscribe` returns the unsubscribe function. */
export interface JobEvents {
  subscribe(listener: (kind: JobEventKind, payload: unknown) => void): () => void;
}

/** A workspace event (kind and payload as the WebSocket delivers them) as a job event, or null
 * for any other kind. */
export function jobEventOf(kind: string, payload: unknown): JobEvent | null {
  if (kind !== "job_progress" && kind !== "job_finished") return null;
  if (payload === null || typeof payload !== "object" || !("job_id" in payload)) return null;
  return kind === "job_progress"
    ? { kind, payload: payload as JobProgressed }
    : { kind, payload: payload as JobFinished };
}

/** Job events for many listeners: the page calls `emit` with each event of its WebSocket (any
 * kind: the others are dropped) and passes `events` to the components that follow jobs. */
export function jobEventHub(): {
  events: JobEvents;
  emit: (kind: string, payload: unknown) => void;
} {
  const listeners = new Set<(kind: JobEventKind, payload: unknown) => void>();
  return {
    events: {
      subscribe(listener) {
        listeners.add(listener);
        return () => listeners.delete(listener);
      },
    },
    emit(kind, payload) {
      if (kind !== "job_progress" && kind !== "job_finished") return;
      for (const listener of listeners) listener(kind, payload);
    },
  };
}

/** A running (or finished) job as the page draws it: its counts so far and its newest roadmap. */
export interface JobView {
  id: string;
  state: JobState;
  progress: JobProgress | null;
  /** The job's newest roadmap (null: none yet); a later call may return a larger one. */
  roadmap: (signal?: AbortSignal) => Promise<RoadmapBuffer | null>;
}

const jobsUrl = (workspace: string): string =>
  `${API}/workspaces/${encodeURIComponent(workspace)}/jobs`;
const jobUrl = (workspace: string, id: string): string =>
  `${jobsUrl(workspace)}/${encodeURIComponent(id)}`;

/** Every planner and sampler, with the JSON Schema of its parameters. */
export const getCatalog = (signal?: AbortSignal): Promise<Catalog> =>
  getJson(`${API}/planners`, signal);

export const startJob = (workspace: string, body: JobStart): Promise<Job> =>
  sendJson("POST", jobsUrl(workspace), body);

export const getJob = (workspace: string, id: string, signal?: AbortSignal): Promise<Job> =>
  getJson(jobUrl(workspace, id), signal);

/** The workspace's jobs, newest first. */
export const listJobs = (workspace: string, limit = 100): Promise<Job[]> =>
  getJson(`${jobsUrl(workspace)}?limit=${limit}`);

/** Asks a job to stop; the job as it is then (still running while it stops: its end comes as a
 * `job_finished` event). */
export const cancelJob = (workspace: string, id: string): Promise<Job> =>
  sendJson("POST", `${jobUrl(workspace, id)}/cancel`, undefined);

/** The job's newest roadmap snapshot (the final one once it ended); null before its first. */
export async function getJobRoadmap(
  workspace: string,
  id: string,
  signal?: AbortSignal,
): Promise<RoadmapBuffer | null> {
  try {
    return parseRoadmap(await getBuffer(`${jobUrl(workspace, id)}/roadmap`, signal));
  } catch (error) {
    if (error instanceof ApiError && error.status === 404) return null;
    throw error;
  }
}
