/** The planner dialog's logic: form fields from the parameter schemas the planners and samplers
 * declare (the catalog's JSON Schemas: nothing here is written per planner), their validation,
 * the job request they make, and a job's state folded from its events. */
import type {
  Job,
  JobEvent,
  JobFileRef,
  JobFinished,
  JobProgress,
  JobState,
  JobStart,
} from "../api/jobs";
import { formatNumber } from "./format";

interface FieldBase {
  name: string;
  description: string;
  /** Declared, but it cannot be changed (`readOnly`/`const`): shown, never sent. */
  fixed: boolean;
}

export interface NumberField extends FieldBase {
  kind: "number" | "integer";
  default: number | null;
  min: number | null;
  /** The value must exceed `min` (JSON Schema's `exclusiveMinimum`). */
  minExclusive: boolean;
  max: number | null;
  step: number | null;
}

export interface BooleanField extends FieldBase {
  kind: "boolean";
  default: boolean | null;
}

export interface ChoiceField extends FieldBase {
  kind: "choice";
  default: string | null;
  choices: string[];
}

export interface StringField extends FieldBase {
  kind: "string";
  default: string | null;
}

export type Field = NumberField | BooleanField | ChoiceField | StringField;

/** What an input holds: a number input also a partial text ("1.", "-"), and null when it is
 * empty (the parameter is then not sent: the planner uses its default). */
export type FieldValue = boolean | number | string | null;
export type FieldValues = Record<string, FieldValue>;
type ParamValue = boolean | number | string;

/** The request's own numbers, with the defaults and bounds of the backend's PlanRequest. */
export const TIME_LIMIT: NumberField = {
  name: "time_limit",
  description: "Seconds for the whole run.",
  fixed: false,
  kind: "number",
  default: 10,
  min: 0,
  minExclusive: true,
  max: null,
  step: 1,
};
export const SEED: NumberField = {
  name: "seed",
  description: "OMPL's random seed; empty: a random one (the job reports it).",
  fixed: false,
  kind: "integer",
  default: null,
  min: 1,
  minExclusive: false,
  max: 2 ** 32 - 1,
  step: 1,
};

const isRecord = (value: unknown): value is Record<string, unknown> =>
  value !== null && typeof value === "object" && !Array.isArray(value);
const numberOr = (value: unknown): number | null => (typeof value === "number" ? value : null);

function field(name: string, schema: unknown): Field {
  if (!isRecord(schema)) throw new Error(`parameter ${name} has no schema`);
  const base: FieldBase = {
    name,
    description: typeof schema["description"] === "string" ? schema["description"] : "",
    fixed: schema["readOnly"] === true || "const" in schema,
  };
  const value = "const" in schema ? schema["const"] : schema["default"];
  const type = schema["type"];
  if (Array.isArray(schema["enum"])) {
    const choices = schema["enum"].filter((c): c is string => typeof c === "string");
    const initial = typeof value === "string" && choices.includes(value) ? value : null;
    return { ...base, kind: "choice", default: initial, choices };
  }
  if (type === "number" || type === "integer") {
    const exclusive = numberOr(schema["exclusiveMinimum"]);
    return {
      ...base,
      kind: type,
      default: numberOr(value),
      min: exclusive ?? numberOr(schema["minimum"]),
      minExclusive: exclusive !== null,
      max: numberOr(schema["maximum"]),
      step: numberOr(schema["x-step"]) ?? (type === "integer" ? 1 : null),
    };
  }
  if (type === "boolean")
    return { ...base, kind: "boolean", default: typeof value === "boolean" ? value : null };
  if (type === "string")
    return { ...base, kind: "string", default: typeof value === "string" ? value : null };
  throw new Error(`parameter ${name} has a type the form cannot show: ${JSON.stringify(type)}`);
}

/** The fields of a parameters object's JSON Schema, in the order it declares them. */
export function fieldsOf(schema: Record<string, unknown>): Field[] {
  const properties = schema["properties"];
  if (!isRecord(properties)) return [];
  return Object.entries(properties).map(([name, property]) => field(name, property));
}

/** Each field at its default. */
export function defaultValues(fields: readonly Field[]): FieldValues {
  return Object.fromEntries(fields.map((f) => [f.name, f.default]));
}

/** A number input's value as a number: null when empty, NaN when it is no number. */
function numberOf(value: FieldValue): number | null {
  if (value === null) return null;
  if (typeof value === "number") return value;
  if (typeof value === "boolean") return Number.NaN;
  return value.trim() === "" ? null : Number(value);
}

/** The value as it is sent (null: not sent), or the message saying what is wrong with it. */
function check(field: Field, value: FieldValue): { value: ParamValue | null } | { error: string } {
  if (field.kind === "number" || field.kind === "integer") {
    const number = numberOf(value);
    if (number === null) return { value: null };
    if (!Number.isFinite(number))
      return { error: field.kind === "integer" ? "must be an integer" : "must be a number" };
    if (field.kind === "integer" && !Number.isInteger(number))
      return { error: "must be an integer" };
    if (field.min !== null) {
      if (field.minExclusive && number <= field.min)
        return { error: `must be > ${String(field.min)}` };
      if (number < field.min) return { error: `must be ≥ ${String(field.min)}` };
    }
    if (field.max !== null && number > field.max)
      return { error: `must be ≤ ${String(field.max)}` };
    return { value: number };
  }
  if (value === null) return { value: null };
  if (field.kind === "boolean")
    return typeof value === "boolean" ? { value } : { error: "must be on or off" };
  if (typeof value !== "string") return { error: "must be text" };
  if (field.kind === "choice" && !field.choices.includes(value))
    return { error: `must be one of ${field.choices.join(", ")}` };
  return { value };
}

/** The message of each invalid value, by field name (none: all valid). */
export function fieldErrors(fields: readonly Field[], values: FieldValues): Record<string, string> {
  const errors: Record<string, string> = {};
  for (const f of fields) {
    if (f.fixed) continue;
    const checked = check(f, values[f.name] ?? null);
    if ("error" in checked) errors[f.name] = checked.error;
  }
  return errors;
}

/** The parameters to send: the valid values that differ from their defaults (what the planner
 * would use anyway is left out, so the job's command line lists only what was chosen). */
export function changedParams(
  fields: readonly Field[],
  values: FieldValues,
): Record<string, ParamValue> {
  const out: Record<string, ParamValue> = {};
  for (const f of fields) {
    if (f.fixed) continue;
    const checked = check(f, values[f.name] ?? null);
    if ("value" in checked && checked.value !== null && checked.value !== f.default)
      out[f.name] = checked.value;
  }
  return out;
}

/** A planner's or sampler's parameters in the form: its name, fields and their values. */
export interface ParamsForm {
  name: string;
  fields: Field[];
  values: FieldValues;
}

/** Everything the dialog asks for one run. */
export interface PlanForm {
  planner: ParamsForm;
  /** The valid-state sampler, for a planner that uses one (null: none, or OMPL's uniform). */
  sampler: ParamsForm | null;
  timeLimit: FieldValue;
  seed: FieldValue;
}

/** The form's invalid values, keyed `params.<name>`, `sampler_params.<name>`, `time_limit` and
 * `seed` (none: it can be sent). */
export function formErrors(form: PlanForm): Record<string, string> {
  const errors: Record<string, string> = {};
  const { planner, sampler } = form;
  for (const [name, error] of Object.entries(fieldErrors(planner.fields, planner.values)))
    errors[`params.${name}`] = error;
  if (sampler !== null) {
    for (const [name, error] of Object.entries(fieldErrors(sampler.fields, sampler.values)))
      errors[`sampler_params.${name}`] = error;
  }
  const own = fieldErrors([TIME_LIMIT, SEED], { time_limit: form.timeLimit, seed: form.seed });
  return { ...errors, ...own };
}

/** The body of POST /jobs for a valid form. What is left empty is not sent, so the backend's
 * defaults apply (a random seed, the outputs named beside the environment). */
export function jobRequest(env: string, query: string | null, form: PlanForm): JobStart {
  const { planner, sampler } = form;
  const request: JobStart["request"] = {
    planner: planner.name,
    params: changedParams(planner.fields, planner.values),
  };
  if (sampler !== null) {
    request.sampler = sampler.name;
    request.sampler_params = changedParams(sampler.fields, sampler.values);
  }
  const timeLimit = numberOf(form.timeLimit);
  if (timeLimit !== null) request.time_limit = timeLimit;
  const seed = numberOf(form.seed);
  if (seed !== null) request.seed = seed;
  return { env, query, request };
}

// --- A job followed by its events -----------------------------------------------------------

/** Where a job is, as far as the dialog heard: `finished` once it ended. */
export interface JobStatus {
  id: string;
  state: JobState;
  progress: JobProgress | null;
  finished: JobFinished | null;
}

const ENDED: ReadonlySet<JobState> = new Set(["succeeded", "failed", "cancelled"]);

/** The status a job's REST record shows (as POST /jobs, GET /jobs/{id} or a cancel returns it). */
export function statusOfJob(job: Job): JobStatus {
  const ended = ENDED.has(job.state);
  return {
    id: job.id,
    state: job.state,
    progress: job.progress,
    finished: ended
      ? {
          job_id: job.id,
          state: job.state,
          result: job.result,
          error: job.error,
          files: job.result?.files ?? [],
        }
      : null,
  };
}

/** The status after an event: another job's events are ignored, and once the job ended nothing
 * changes it any more. */
export function applyJobEvent(status: JobStatus, event: JobEvent): JobStatus {
  if (event.payload.job_id !== status.id || status.finished !== null) return status;
  if (event.kind === "job_progress")
    return { ...status, state: event.payload.state, progress: event.payload.progress };
  return { ...status, state: event.payload.state, finished: event.payload };
}

/** The status after a record of the job (the answer to a cancel): only its end is taken, as
 * the events may have told more than a record fetched meanwhile. */
export function mergeJobStatus(status: JobStatus, job: Job): JobStatus {
  if (job.id !== status.id || status.finished !== null) return status;
  const record = statusOfJob(job);
  return record.finished === null ? status : record;
}

const count = (n: number, noun: string): string => `${n} ${noun}${n === 1 ? "" : "s"}`;

/** "running · 56 nodes · 251 edges · 2 components · 2.4 s". */
export function progressText(status: JobStatus): string {
  const parts: string[] = [status.state];
  const p = status.progress;
  if (p !== null) {
    parts.push(count(p.nodes, "node"), count(p.edges, "edge"), count(p.components, "component"));
    parts.push(`${p.elapsed.toFixed(1)} s`);
  }
  return parts.join(" · ");
}

const fileText = (file: JobFileRef): string => `${file.path} (r${file.revision})`;

/** The outcome of an ended job in words: solved or not and the path's length, or the error. */
export function resultText(finished: JobFinished): string {
  const result = finished.result;
  if (result === null || !("solved" in result)) {
    const { state, error } = finished;
    return error === null || error === state ? state : `${state}: ${error}`;
  }
  const length = `path length ${formatNumber(result.path_length)}`;
  const simplified = `simplified ${formatNumber(result.simplified_length)}`;
  const solved = result.solved
    ? `solved${result.exact ? "" : " approximately"}, ${length} (${simplified})`
    : "not solved";
  const counts =
    `${count(result.nodes, "node")}, ${count(result.edges, "edge")}, ` +
    `${count(result.connected_components, "component")} in ${result.time.toFixed(1)} s`;
  const files = finished.files.length ? `; saved ${finished.files.map(fileText).join(", ")}` : "";
  return `${solved}; ${counts}${files}`;
}
