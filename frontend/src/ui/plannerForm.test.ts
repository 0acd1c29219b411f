import { describe, expect, it } from "vitest";
import {
  jobEventHub,
  jobEventOf,
  type Job,
  type JobEvent,
  type JobEventKind,
  type JobFinished,
} from "../api/jobs";
import {
  SEED,
  TIME_LIMIT,
  applyJobEvent,
  changedParams,
  defaultValues,
  fieldErrors,
  fieldsOf,
  formErrors,
  jobRequest,
  mergeJobStatus,
  progressText,
  resultText,
  statusOfJob,
  type PlanForm,
} from "./plannerForm";

// Schemas as GET /api/v1/planners gives them (descriptions shortened).
const PRM = {
  $schema: "https://json-schema.org/draft/2020-12/schema",
  title: "PRM",
  type: "object",
  properties: {
    max_nearest_neighbors: {
      title: "max_nearest_neighbors",
      description: "Nearest milestones each new milestone tries to connect to.",
      type: "integer",
      default: 10,
      minimum: 8.0,
      maximum: 1000.0,
      "x-step": 1.0,
    },
  },
  additionalProperties: false,
};
const RRT = {
  type: "object",
  properties: {
    range: {
      description: "Longest motion added in one step.",
      type: "number",
      default: 0.0,
      minimum: 0.0,
      maximum: 10000.0,
      "x-step": 1.0,
    },
    goal_bias: {
      description: "Probability of steering towards the goal.",
      type: "number",
      default: 0.05,
      minimum: 0.0,
      maximum: 1.0,
      "x-step": 0.05,
    },
    intermediate_states: {
      description: "Add the states along each extension.",
      type: "boolean",
      default: false,
    },
  },
};
const BITSTAR = {
  type: "object",
  properties: {
    use_k_nearest: { description: "k nearest.", type: "boolean", default: true },
    delay_rewiring_to_first_solution: {
      description: "No effect in OMPL 2.0.",
      type: "boolean",
      default: false,
      const: false,
      readOnly: true,
    },
  },
};
const GAUSSIAN = {
  type: "object",
  properties: {
    stddev: {
      description: "Spread of the Gaussian distance between a pair.",
      type: "number",
      default: 0.02,
      exclusiveMinimum: 0.0,
      maximum: 1.0,
      "x-step": 0.005,
    },
  },
};
// An enum as the catalog writes one (ParamSpec.value_schema), and a free string.
const CHOICES = {
  type: "object",
  properties: {
    heuristic: {
      description: "Which heuristic.",
      type: "string",
      enum: ["euclidean", "none"],
      default: "none",
    },
    tag: { description: "A label.", type: "string", default: "" },
  },
};

const planner = (name: string, schema: Record<string, unknown>, values = {}) => {
  const fields = fieldsOf(schema);
  return { name, fields, values: { ...defaultValues(fields), ...values } };
};
const form = (changes: Partial<PlanForm> = {}): PlanForm => ({
  planner: planner("PRM", PRM),
  sampler: null,
  timeLimit: TIME_LIMIT.default,
  seed: SEED.default,
  ...changes,
});

describe("fields from a parameter schema", () => {
  it("makes an integer field with its range, step and default", () => {
    expect(fieldsOf(PRM)).toEqual([
      {
        name: "max_nearest_neighbors",
        description: "Nearest milestones each new milestone tries to connect to.",
        fixed: false,
        kind: "integer",
        default: 10,
        min: 8,
        minExclusive: false,
        max: 1000,
        step: 1,
      },
    ]);
  });

  it("makes number and boolean fields, in the schema's order", () => {
    const fields = fieldsOf(RRT);
    expect(fields.map((f) => [f.name, f.kind, f.default])).toEqual([
      ["range", "number", 0],
      ["goal_bias", "number", 0.05],
      ["intermediate_states", "boolean", false],
    ]);
    expect(fields[1]).toMatchObject({ min: 0, max: 1, step: 0.05, minExclusive: false });
  });

  it("reads an exclusive minimum", () => {
    expect(fieldsOf(GAUSSIAN)[0]).toMatchObject({ min: 0, minExclusive: true, max: 1 });
  });

  it("marks a const/readOnly parameter fixed at its value", () => {
    const fixed = fieldsOf(BITSTAR)[1]!;
    expect(fixed).toMatchObject({ kind: "boolean", fixed: true, default: false });
    expect(fieldsOf(BITSTAR)[0]!.fixed).toBe(false);
  });

  it("makes choice and string fields", () => {
    expect(fieldsOf(CHOICES)).toEqual([
      {
        name: "heuristic",
        description: "Which heuristic.",
        fixed: false,
        kind: "choice",
        default: "none",
        choices: ["euclidean", "none"],
      },
      { name: "tag", description: "A label.", fixed: false, kind: "string", default: "" },
    ]);
  });

  it("gives an integer without a step a step of 1, a field without a default none", () => {
    const [field] = fieldsOf({ properties: { k: { type: "integer" } } });
    expect(field).toMatchObject({ step: 1, default: null, min: null, max: null, description: "" });
  });

  it("has no fields for a schema without properties, and refuses a type it cannot show", () => {
    expect(fieldsOf({ type: "object", properties: {} })).toEqual([]);
    expect(fieldsOf({ type: "object" })).toEqual([]);
    expect(() => fieldsOf({ properties: { points: { type: "array" } } })).toThrow(
      'parameter points has a type the form cannot show: "array"',
    );
  });

  it("starts every field at its default", () => {
    expect(defaultValues(fieldsOf(RRT))).toEqual({
      range: 0,
      goal_bias: 0.05,
      intermediate_states: false,
    });
  });
});

describe("validating values", () => {
  const prm = fieldsOf(PRM);
  const errorOf = (value: number | string | boolean | null) =>
    fieldErrors(prm, { max_nearest_neighbors: value })["max_nearest_neighbors"];

  it("checks a number's range", () => {
    expect(errorOf(7)).toBe("must be ≥ 8");
    expect(errorOf(1001)).toBe("must be ≤ 1000");
    expect(errorOf(8)).toBeUndefined();
    expect(errorOf(1000)).toBeUndefined();
  });

  it("checks an exclusive minimum", () => {
    const gaussian = fieldsOf(GAUSSIAN);
    expect(fieldErrors(gaussian, { stddev: 0 })).toEqual({ stddev: "must be > 0" });
    expect(fieldErrors(gaussian, { stddev: 0.001 })).toEqual({});
  });

  it("wants integers whole and numbers numeric, from what an input holds", () => {
    expect(errorOf(10.5)).toBe("must be an integer");
    expect(errorOf("-")).toBe("must be an integer");
    expect(errorOf("12")).toBeUndefined();
    expect(fieldErrors(fieldsOf(RRT), { goal_bias: "0." })).toEqual({});
    expect(fieldErrors(fieldsOf(RRT), { goal_bias: "." })).toEqual({
      goal_bias: "must be a number",
    });
  });

  it("lets a field be empty: the planner's default applies", () => {
    expect(errorOf(null)).toBeUndefined();
    expect(errorOf(" ")).toBeUndefined();
  });

  it("checks booleans, choices and strings", () => {
    const fields = fieldsOf(CHOICES);
    expect(fieldErrors(fields, { heuristic: "manhattan", tag: "x" })).toEqual({
      heuristic: "must be one of euclidean, none",
    });
    expect(fieldErrors(fields, { heuristic: "euclidean", tag: 3 })).toEqual({
      tag: "must be text",
    });
    expect(fieldErrors(fieldsOf(RRT), { intermediate_states: "yes" })).toEqual({
      intermediate_states: "must be on or off",
    });
  });

  it("ignores fixed fields", () => {
    expect(fieldErrors(fieldsOf(BITSTAR), { delay_rewiring_to_first_solution: "x" })).toEqual({});
  });

  it("keys the form's errors by where they go in the request", () => {
    const errors = formErrors(
      form({
        planner: planner("PRM", PRM, { max_nearest_neighbors: 3 }),
        sampler: planner("gaussian", GAUSSIAN, { stddev: 2 }),
        timeLimit: 0,
        seed: 0,
      }),
    );
    expect(errors).toEqual({
      "params.max_nearest_neighbors": "must be ≥ 8",
      "sampler_params.stddev": "must be ≤ 1",
      time_limit: "must be > 0",
      seed: "must be ≥ 1",
    });
    expect(formErrors(form({ seed: 2 ** 32 }))).toEqual({ seed: "must be ≤ 4294967295" });
    expect(formErrors(form({ seed: 1.5 }))).toEqual({ seed: "must be an integer" });
    expect(formErrors(form())).toEqual({});
  });
});

describe("the job request", () => {
  it("sends only the parameters changed from their defaults", () => {
    const fields = fieldsOf(RRT);
    const values = { range: "2.5", goal_bias: 0.05, intermediate_states: true };
    expect(changedParams(fields, values)).toEqual({ range: 2.5, intermediate_states: true });
    expect(changedParams(fields, { range: null, goal_bias: "" })).toEqual({});
  });

  it("never sends a fixed parameter", () => {
    const values = { use_k_nearest: false, delay_rewiring_to_first_solution: true };
    expect(changedParams(fieldsOf(BITSTAR), values)).toEqual({ use_k_nearest: false });
  });

  it("builds the body of POST /jobs", () => {
    const body = jobRequest(
      "maze.env",
      "maze.query",
      form({
        planner: planner("PRM", PRM, { max_nearest_neighbors: 12 }),
        sampler: planner("gaussian", GAUSSIAN, { stddev: 0.05 }),
        timeLimit: 3,
        seed: 7,
      }),
    );
    expect(body).toEqual({
      env: "maze.env",
      query: "maze.query",
      request: {
        planner: "PRM",
        params: { max_nearest_neighbors: 12 },
        sampler: "gaussian",
        sampler_params: { stddev: 0.05 },
        time_limit: 3,
        seed: 7,
      },
    });
  });

  it("leaves out the sampler, and an empty seed or time limit, for the backend's defaults", () => {
    const body = jobRequest(
      "arm.env",
      null,
      form({ planner: planner("RRT", RRT), timeLimit: "", seed: null }),
    );
    expect(body).toEqual({ env: "arm.env", query: null, request: { planner: "RRT", params: {} } });
  });
});

// A job as POST /jobs returns it, and its events as the WebSocket delivers them.
const queued: Job = {
  id: "320392614b925aa6",
  workspace_id: "437440b6517ef05a",
  owner: "admin",
  kind: "plan",
  state: "queued",
  request: {
    planner: "PRM",
    sampler: null,
    params: { max_nearest_neighbors: 12 },
    sampler_params: {},
    time_limit: 3.0,
    seed: 796788357,
    resolution: 0.01,
    query: 0,
    simplify: true,
  },
  benchmark: null,
  files: {
    env: { path: "maze.env", revision: 1 },
    query: { path: "maze.query", revision: 1 },
    map: null,
    meshes: [
      { path: "robot.g", revision: 1 },
      { path: "wall.g", revision: 1 },
    ],
    out_map: "maze-PRM-796788357.map",
    out_path: "maze-PRM-796788357.path",
    out_csv: null,
    out_log: null,
  },
  progress: null,
  result: null,
  error: null,
  command:
    "vizmo plan maze.env --query maze.query --planner PRM --time 3.0 --seed 796788357 " +
    "--param max_nearest_neighbors=12 --out-map maze-PRM-796788357.map " +
    "--out-path maze-PRM-796788357.path",
  created_at: "2026-12-19T22:02:29.516874Z",
  started_at: null,
  finished_at: null,
};
const counts = { collision_checks: 4499, runs_done: 0, runs_total: 0 };
const progressed = (id: string, nodes: number): JobEvent => ({
  kind: "job_progress",
  payload: {
    job_id: id,
    state: "running",
    progress: { elapsed: 2.365, nodes, edges: 251, components: 2, ...counts },
  },
});
const files = [
  { path: "maze-PRM-796788357.map", revision: 1 },
  { path: "maze-PRM-796788357.path", revision: 1 },
];
const result = {
  solved: true,
  exact: true,
  time: 0.0839,
  nodes: 56,
  edges: 251,
  connected_components: 2,
  path_length: 12.626949310019633,
  simplified_length: 11.597125519896366,
  collision_checks: 5994,
  files,
};
const ended: JobFinished = { job_id: queued.id, state: "succeeded", result, error: null, files };
const finished: JobEvent = { kind: "job_finished", payload: ended };

describe("following a job", () => {
  it("starts from the job's record", () => {
    expect(statusOfJob(queued)).toEqual({
      id: queued.id,
      state: "queued",
      progress: null,
      finished: null,
    });
  });

  it("takes its progress and its end from the events, and nothing after the end", () => {
    let status = statusOfJob(queued);
    status = applyJobEvent(status, progressed(queued.id, 56));
    expect(status.state).toBe("running");
    expect(status.progress?.nodes).toBe(56);
    expect(applyJobEvent(status, progressed("another job", 99))).toBe(status);
    status = applyJobEvent(status, finished);
    expect(status.state).toBe("succeeded");
    expect(status.finished?.files).toEqual(files);
    expect(applyJobEvent(status, progressed(queued.id, 60))).toBe(status);
  });

  it("takes only the end from a record fetched meanwhile", () => {
    const running = applyJobEvent(statusOfJob(queued), progressed(queued.id, 56));
    expect(mergeJobStatus(running, { ...queued, state: "running" })).toBe(running);
    const cancelled = { ...queued, state: "cancelled" as const, error: "cancelled" };
    expect(mergeJobStatus(running, cancelled).finished).toEqual({
      job_id: queued.id,
      state: "cancelled",
      result: null,
      error: "cancelled",
      files: [],
    });
  });

  it("says how far it got and how it ended", () => {
    const status = applyJobEvent(statusOfJob(queued), progressed(queued.id, 56));
    expect(progressText(statusOfJob(queued))).toBe("queued");
    expect(progressText(status)).toBe("running · 56 nodes · 251 edges · 2 components · 2.4 s");
    expect(resultText(ended)).toBe(
      "solved, path length 12.627 (simplified 11.597); 56 nodes, 251 edges, 2 components in " +
        "0.1 s; saved maze-PRM-796788357.map (r1), maze-PRM-796788357.path (r1)",
    );
    const unsolved = { ...result, solved: false, files: [] };
    expect(
      resultText({ job_id: "j", state: "succeeded", result: unsolved, error: null, files: [] }),
    ).toBe("not solved; 56 nodes, 251 edges, 2 components in 0.1 s");
    expect(
      resultText({ job_id: "j", state: "failed", result: null, error: "no query", files: [] }),
    ).toBe("failed: no query");
    expect(
      resultText({ job_id: "j", state: "cancelled", result: null, error: "cancelled", files: [] }),
    ).toBe("cancelled");
    const one = { elapsed: 0.5, nodes: 1, edges: 1, components: 1, ...counts };
    expect(progressText({ ...status, progress: one })).toBe(
      "running · 1 node · 1 edge · 1 component · 0.5 s",
    );
  });
});

describe("job events", () => {
  it("reads job events and passes over the others", () => {
    expect(jobEventOf("job_finished", ended)).toEqual(finished);
    expect(jobEventOf("files_changed", { files: [] })).toBeNull();
    expect(jobEventOf("job_progress", null)).toBeNull();
  });

  it("hands the page's job events to every subscriber until it unsubscribes", () => {
    const hub = jobEventHub();
    const heard: [JobEventKind, unknown][] = [];
    const stop = hub.events.subscribe((kind, payload) => heard.push([kind, payload]));
    hub.emit("presence", {});
    hub.emit("job_finished", ended);
    stop();
    hub.emit("job_progress", progressed(queued.id, 1).payload);
    expect(heard).toEqual([["job_finished", ended]]);
  });
});
