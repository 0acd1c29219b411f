/** Run a planner on the scene's query as a job: the planner (and sampler) and the form its
 * declared parameters make, then the job's progress from the workspace's events, its command
 * line, and its result. The job goes on when the dialog is closed; reopened, it shows it still. */
import {
  Alert,
  Button,
  Code,
  Group,
  Modal,
  NumberInput,
  ScrollArea,
  Select,
  Stack,
  Switch,
  Text,
  TextInput,
} from "@mantine/core";
import { useEffect, useMemo, useRef, useState } from "react";
import { errorText } from "../api/http";
import {
  cancelJob,
  getCatalog,
  getJobRoadmap,
  jobEventOf,
  startJob,
  type Catalog,
  type JobEvent,
  type JobEvents,
  type JobFileRef,
  type JobView,
  type SamplerInfo,
} from "../api/jobs";
import {
  SEED,
  TIME_LIMIT,
  applyJobEvent,
  defaultValues,
  fieldsOf,
  formErrors,
  jobRequest,
  mergeJobStatus,
  progressText,
  resultText,
  statusOfJob,
  type Field,
  type FieldValue,
  type FieldValues,
  type JobStatus,
  type PlanForm,
} from "./plannerForm";

/** Roadmaps offered to the page at most this often while the job runs. */
const ROADMAP_INTERVAL_MS = 500;

/** The parameters' defaults; none for a schema the form cannot show (its error is shown). */
function defaultsOf(schema: Record<string, unknown>): FieldValues {
  try {
    return defaultValues(fieldsOf(schema));
  } catch {
    return {};
  }
}

interface Props {
  opened: boolean;
  onClose: () => void;
  workspace: string;
  /** The environment (or .cfg problem) file planned in. */
  env: string;
  /** The query file; null: the problem file's own query. */
  query: string | null;
  events: JobEvents;
  /** The running job, at most twice a second once it has nodes: the page fetches and draws its
   * roadmap (aborting the previous fetch if it is still going). */
  onRoadmap: (job: JobView) => void;
  /** The job ended: the files it saved (none when it failed or was cancelled). */
  onFinished: (files: JobFileRef[]) => void;
}

export function PlannerDialog({
  opened,
  onClose,
  workspace,
  env,
  query,
  events,
  onRoadmap,
  onFinished,
}: Props) {
  const [catalog, setCatalog] = useState<Catalog | null>(null);
  const [plannerName, setPlannerName] = useState<string | null>(null);
  const [samplerName, setSamplerName] = useState<string | null>(null);
  const [params, setParams] = useState<FieldValues>({});
  const [samplerParams, setSamplerParams] = useState<FieldValues>({});
  const [timeLimit, setTimeLimit] = useState<FieldValue>(TIME_LIMIT.default);
  const [seed, setSeed] = useState<FieldValue>(SEED.default);
  const [status, setStatus] = useState<JobStatus | null>(null);
  const [command, setCommand] = useState<string | null>(null);
  const [busy, setBusy] = useState(false);
  const [error, setError] = useState<string | null>(null);

  // Events that arrive while the job is being started, before its id is known.
  const early = useRef<JobEvent[] | null>(null);
  const lastRoadmap = useRef(0);
  const reported = useRef<string | null>(null);
  const callbacks = useRef({ onRoadmap, onFinished });
  useEffect(() => {
    callbacks.current = { onRoadmap, onFinished };
  });

  useEffect(
    () =>
      events.subscribe((kind, payload) => {
        const event = jobEventOf(kind, payload);
        if (event === null) return;
        if (early.current !== null) early.current.push(event);
        else setStatus((s) => (s === null ? s : applyJobEvent(s, event)));
      }),
    [events],
  );

  useEffect(() => {
    if (!opened || catalog !== null) return;
    const controller = new AbortController();
    getCatalog(controller.signal)
      .then((loaded) => {
        setCatalog(loaded);
        const first = loaded.planners[0];
        if (first !== undefined) pickPlanner(first.name, loaded);
        const sampler = loaded.samplers[0];
        if (sampler !== undefined) pickSampler(sampler.name, loaded);
      })
      .catch((e: unknown) => controller.signal.aborted || setError(errorText(e)));
    return () => controller.abort();
  }, [opened, catalog]);

  const planner = catalog?.planners.find((p) => p.name === plannerName) ?? null;
  const sampler: SamplerInfo | null =
    planner?.uses_sampler === true
      ? (catalog?.samplers.find((s) => s.name === samplerName) ?? null)
      : null;
  const fields = useMemo(() => {
    try {
      return {
        planner: planner === null ? [] : fieldsOf(planner.schema),
        sampler: sampler === null ? [] : fieldsOf(sampler.schema),
        error: null,
      };
    } catch (e) {
      return { planner: [], sampler: [], error: errorText(e) };
    }
  }, [planner, sampler]);

  function pickPlanner(name: string, from: Catalog) {
    const picked = from.planners.find((p) => p.name === name);
    setPlannerName(name);
    setParams(picked === undefined ? {} : defaultsOf(picked.schema));
  }

  function pickSampler(name: string, from: Catalog) {
    const picked = from.samplers.find((s) => s.name === name);
    setSamplerName(name);
    setSamplerParams(picked === undefined ? {} : defaultsOf(picked.schema));
  }

  const form: PlanForm | null =
    planner === null
      ? null
      : {
          planner: { name: planner.name, fields: fields.planner, values: params },
          sampler:
            sampler === null
              ? null
              : { name: sampler.name, fields: fields.sampler, values: samplerParams },
          timeLimit,
          seed,
        };
  const errors = form === null ? {} : formErrors(form);
  const running = status !== null && status.finished === null;

  // The running job's roadmap, throttled; its end, once.
  useEffect(() => {
    if (status === null) return;
    const { id, state, progress, finished } = status;
    if (finished !== null) {
      if (reported.current === id) return;
      reported.current = id;
      callbacks.current.onFinished(finished.files);
      return;
    }
    if (state !== "running" || progress === null || progress.nodes === 0) return;
    const now = performance.now();
    if (now - lastRoadmap.current < ROADMAP_INTERVAL_MS) return;
    lastRoadmap.current = now;
    callbacks.current.onRoadmap({
      id,
      state,
      progress,
      roadmap: (signal) => getJobRoadmap(workspace, id, signal),
    });
  }, [status, workspace]);

  const start = async () => {
    if (form === null || Object.keys(errors).length > 0) return;
    setError(null);
    setBusy(true);
    early.current = [];
    try {
      const job = await startJob(workspace, jobRequest(env, query, form));
      const heard = early.current;
      early.current = null;
      lastRoadmap.current = 0;
      setCommand(job.command);
      setStatus(heard.reduce(applyJobEvent, statusOfJob(job)));
    } catch (e) {
      early.current = null;
      setError(errorText(e));
    } finally {
      setBusy(false);
    }
  };

  const cancel = async () => {
    if (status === null) return;
    setError(null);
    setBusy(true);
    try {
      const job = await cancelJob(workspace, status.id);
      setStatus((s) => (s === null ? s : mergeJobStatus(s, job)));
    } catch (e) {
      setError(errorText(e));
    } finally {
      setBusy(false);
    }
  };

  const locked = running || busy;
  return (
    <Modal opened={opened} onClose={onClose} title="Run a planner" size="lg">
      <Stack gap="xs" data-testid="planner-dialog">
        <Text size="xs" c="dimmed">
          {env}
          {query === null ? " (its own query)" : `, query ${query}`}
        </Text>
        {catalog !== null && (
          <Select
            label="Planner"
            aria-label="planner"
            data={catalog.planners.map((p) => p.name)}
            value={plannerName}
            onChange={(name) => name !== null && pickPlanner(name, catalog)}
            allowDeselect={false}
            disabled={locked}
            description={planner?.description}
            searchable
          />
        )}
        {catalog !== null && planner?.uses_sampler === true && catalog.samplers.length > 0 && (
          <Select
            label="Valid-state sampler"
            aria-label="sampler"
            data={catalog.samplers.map((s) => s.name)}
            value={samplerName}
            onChange={(name) => name !== null && pickSampler(name, catalog)}
            allowDeselect={false}
            disabled={locked}
            description={sampler?.description}
          />
        )}
        {fields.error !== null && <Alert color="red">{fields.error}</Alert>}
        <ScrollArea.Autosize mah="30vh" type="auto" offsetScrollbars>
          <Stack gap="xs">
            <FieldInputs
              fields={fields.planner}
              values={params}
              onChange={(name, value) => setParams((v) => ({ ...v, [name]: value }))}
              errors={errors}
              prefix="params."
              labelPrefix=""
              disabled={locked}
            />
            <FieldInputs
              fields={fields.sampler}
              values={samplerParams}
              onChange={(name, value) => setSamplerParams((v) => ({ ...v, [name]: value }))}
              errors={errors}
              prefix="sampler_params."
              labelPrefix="sampler "
              disabled={locked}
            />
          </Stack>
        </ScrollArea.Autosize>
        <Group grow align="flex-start">
          <FieldInput
            field={TIME_LIMIT}
            label="Time limit (s)"
            ariaLabel="time_limit"
            value={timeLimit}
            onChange={setTimeLimit}
            error={errors["time_limit"]}
            disabled={locked}
          />
          <FieldInput
            field={SEED}
            label="Seed"
            ariaLabel="seed"
            value={seed}
            onChange={setSeed}
            error={errors["seed"]}
            disabled={locked}
            placeholder="random"
          />
        </Group>
        {error !== null && <Alert color="red">{error}</Alert>}
        {status !== null && (
          <Text size="sm" data-testid="planner-progress">
            {progressText(status)}
          </Text>
        )}
        {command !== null && (
          <Code block data-testid="planner-command" style={{ whiteSpace: "pre-wrap" }}>
            {command}
          </Code>
        )}
        {status?.finished != null && (
          <Alert
            color={status.finished.state === "succeeded" ? "green" : "yellow"}
            data-testid="planner-result"
          >
            {resultText(status.finished)}
          </Alert>
        )}
        <Group justify="flex-end">
          {running && (
            <Button
              variant="default"
              onClick={() => void cancel()}
              disabled={busy}
              data-testid="planner-cancel"
            >
              Cancel job
            </Button>
          )}
          <Button
            onClick={() => void start()}
            disabled={form === null || Object.keys(errors).length > 0 || locked}
            loading={busy && !running}
            data-testid="planner-start"
          >
            Start
          </Button>
        </Group>
      </Stack>
    </Modal>
  );
}

function FieldInputs({
  fields,
  values,
  onChange,
  errors,
  prefix,
  labelPrefix,
  disabled,
}: {
  fields: readonly Field[];
  values: FieldValues;
  onChange: (name: string, value: FieldValue) => void;
  errors: Record<string, string>;
  /** Of the fields' keys in {@link formErrors}. */
  prefix: string;
  /** Of the inputs' aria-labels, which are the parameters' names. */
  labelPrefix: string;
  disabled: boolean;
}) {
  return fields.map((field) => (
    <FieldInput
      key={field.name}
      field={field}
      label={field.name}
      ariaLabel={labelPrefix + field.name}
      value={values[field.name] ?? null}
      onChange={(value) => onChange(field.name, value)}
      error={errors[prefix + field.name]}
      disabled={disabled}
    />
  ));
}

/** The input a field's kind calls for; a fixed one is shown, disabled. */
function FieldInput({
  field,
  label,
  ariaLabel,
  value,
  onChange,
  error,
  disabled,
  placeholder,
}: {
  field: Field;
  label: string;
  ariaLabel: string;
  value: FieldValue;
  onChange: (value: FieldValue) => void;
  error: string | undefined;
  disabled: boolean;
  placeholder?: string;
}) {
  const common = {
    label,
    "aria-label": ariaLabel,
    description: field.description,
    disabled: disabled || field.fixed,
  };
  switch (field.kind) {
    case "boolean":
      return (
        <Switch
          {...common}
          checked={value === true}
          onChange={(e) => onChange(e.currentTarget.checked)}
          error={error}
        />
      );
    case "choice":
      return (
        <Select
          {...common}
          data={field.choices}
          value={typeof value === "string" ? value : null}
          onChange={onChange}
          error={error}
        />
      );
    case "string":
      return (
        <TextInput
          {...common}
          value={typeof value === "string" ? value : ""}
          onChange={(e) => onChange(e.currentTarget.value === "" ? null : e.currentTarget.value)}
          error={error}
        />
      );
    default:
      return (
        <NumberInput
          {...common}
          value={typeof value === "number" || typeof value === "string" ? value : ""}
          onChange={(v) => onChange(v === "" ? null : v)}
          min={field.min ?? undefined}
          max={field.max ?? undefined}
          step={field.step ?? undefined}
          allowDecimal={field.kind === "number"}
          clampBehavior="none"
          placeholder={placeholder ?? (field.default === null ? undefined : String(field.default))}
          error={error}
        />
      );
  }
}
