/** Edit a workspace's environment, roadmap, path, query or OMPL.app problem file as text. The
 * backend reads the text as the user types (debounced) and its errors are marked on their
 * lines; Apply saves the text as the file's next revision, and the files_changed event that
 * follows makes the viewer reload the scene. A save on a stale revision (someone saved
 * meanwhile) offers to reload the file or to save the text under a new name.
 *
 * The draft lives in this component, so closing the dialog and opening it again keeps
 * unapplied text; another file can be opened once the text is applied or reverted. */
import {
  Alert,
  Button,
  Group,
  List,
  Loader,
  Modal,
  Select,
  Stack,
  Text,
  TextInput,
} from "@mantine/core";
import { useEffect, useMemo, useRef, useState } from "react";
import { ApiError, errorText } from "../../api/http";
import { errorLabel, summaryText, type CheckTextResponse } from "./checks";
import { CodeEditor } from "./CodeEditor";
import { checkText, downloadText, saveText } from "./textApi";
import {
  copyPath,
  editableFiles,
  firstChoice,
  formatOf,
  MAX_TEXT_LENGTH,
  newerRevision,
  type WorkspaceFile,
} from "./textFiles";

/** Milliseconds without typing before the text is checked. */
const CHECK_DELAY = 400;

interface Props {
  opened: boolean;
  onClose: () => void;
  workspaceId: string;
  /** The workspace's files at their newest revisions (as the file list gives them). */
  files: WorkspaceFile[];
  /** The file to open when the dialog opens (falls back to the first editable file). */
  initialPath: string | null;
  /** The environment on screen: roadmaps, paths and queries are checked in its layout. */
  env: string | null;
}

/** The file the text came from: its path, the revision it is based on, its saved text. */
interface OpenFile {
  path: string;
  base: number;
  saved: string;
}

/** A check of one text: the backend's answer, or why it could not check (say, the
 * environment does not load), which does not hold up saving. */
type Check = { text: string; answer: CheckTextResponse } | { text: string; refused: string };

export function TextEditorDialog({ opened, onClose, workspaceId, files, initialPath, env }: Props) {
  const [file, setFile] = useState<OpenFile | null>(null);
  const [text, setText] = useState("");
  const [loading, setLoading] = useState<string | null>(null);
  const [loadError, setLoadError] = useState<string | null>(null);
  const [check, setCheck] = useState<Check | null>(null);
  const [saving, setSaving] = useState(false);
  const [saveError, setSaveError] = useState<string | null>(null);
  const [notice, setNotice] = useState<string | null>(null);
  const [conflict, setConflict] = useState(false);
  const [copyName, setCopyName] = useState("");
  const loads = useRef(0);
  const wasOpened = useRef(false);

  const dirty = file !== null && text !== file.saved;

  const load = async (path: string) => {
    const token = ++loads.current;
    setLoading(path);
    setLoadError(null);
    try {
      const found = await downloadText(workspaceId, path);
      if (token !== loads.current) return;
      if (found.text.length > MAX_TEXT_LENGTH) {
        const size = (found.text.length / 1024 / 1024).toFixed(1);
        setLoadError(`${path} holds ${size} MB of text: too much to edit here.`);
        return;
      }
      setFile({ path, base: found.revision, saved: found.text });
      setText(found.text);
      setCheck(null);
      setConflict(false);
      setSaveError(null);
      setNotice(null);
    } catch (error) {
      if (token === loads.current) setLoadError(errorText(error));
    } finally {
      if (token === loads.current) setLoading(null);
    }
  };

  // On opening, the file asked for; while open, a newer revision of an unchanged text.
  useEffect(() => {
    const justOpened = opened && !wasOpened.current;
    wasOpened.current = opened;
    if (!opened || dirty || loading !== null) return;
    const wanted = justOpened || file === null ? firstChoice(files, initialPath) : file.path;
    if (wanted === null) return;
    if (wanted !== file?.path || newerRevision(files, wanted, file.base) !== null) {
      void load(wanted);
    }
    // Only these: the others change with the draft, which must not reload it.
  }, [opened, files, initialPath]);

  const path = file?.path ?? null;
  useEffect(() => {
    if (path === null) return;
    const controller = new AbortController();
    const timer = window.setTimeout(() => {
      checkText(workspaceId, path, text, env, controller.signal).then(
        (answer) => setCheck({ text, answer }),
        (error: unknown) => {
          if (!controller.signal.aborted) setCheck({ text, refused: errorText(error) });
        },
      );
    }, CHECK_DELAY);
    return () => {
      window.clearTimeout(timer);
      controller.abort();
    };
  }, [workspaceId, path, text, env]);

  const current = check !== null && check.text === text ? check : null;
  const answer = current !== null && "answer" in current ? current.answer : null;
  const canApply =
    dirty && !saving && !conflict && current !== null && (answer === null || answer.ok);
  const checked = useMemo(
    () =>
      current === null
        ? null
        : { text: current.text, errors: "answer" in current ? current.answer.errors : [] },
    [current],
  );
  const newer = file === null ? null : newerRevision(files, file.path, file.base);

  const saved = (path: string, revision: number) => {
    setFile({ path, base: revision, saved: text });
    setConflict(false);
    setNotice(`Saved ${path} as revision ${revision}; the scene reloads.`);
  };

  const apply = async () => {
    if (file === null) return;
    setSaving(true);
    setSaveError(null);
    setNotice(null);
    try {
      saved(file.path, (await saveText(workspaceId, file.path, text, file.base)).revision);
    } catch (error) {
      if (error instanceof ApiError && error.status === 409) {
        setConflict(true);
        setCopyName(copyPath(file.path, files));
      } else {
        setSaveError(errorText(error));
      }
    } finally {
      setSaving(false);
    }
  };

  const saveCopy = async () => {
    const name = copyName.trim();
    setSaving(true);
    setSaveError(null);
    try {
      saved(name, (await saveText(workspaceId, name, text, null)).revision);
    } catch (error) {
      const exists = error instanceof ApiError && error.status === 409;
      setSaveError(exists ? `${name} exists already: choose another name.` : errorText(error));
    } finally {
      setSaving(false);
    }
  };

  const copyNameError =
    formatOf(copyName.trim()) === null
      ? "Give a name ending in .env, .robot, .map, .cfgmap, .path, .query or .cfg"
      : null;
  const choices = editableFiles(files).map((f) => f.path);
  if (path !== null && !choices.includes(path)) choices.unshift(path);
  const format = path === null ? null : formatOf(path);

  return (
    <Modal opened={opened} onClose={onClose} title="Edit as text" size="xl">
      <Stack gap="xs">
        <Select
          label="File"
          data={choices}
          value={loading ?? path}
          onChange={(value) => {
            if (value !== null) void load(value);
          }}
          searchable
          allowDeselect={false}
          disabled={dirty || saving}
          description={dirty ? "Apply or revert the changes to open another file." : undefined}
          nothingFoundMessage="No environment, roadmap, path, query or problem files"
        />
        {loadError && <Alert color="red">{loadError}</Alert>}
        {loading !== null && <Loader size="sm" />}
        {file !== null && format !== null && (
          <CodeEditor value={text} format={format} checked={checked} onChange={setText} />
        )}
        {file !== null && <CheckReport check={current} />}
        {dirty && newer !== null && !conflict && (
          <Text size="sm" c="orange">
            Revision {newer} of {file.path} was saved meanwhile: Apply will offer to reload it or to
            save your text as a new file.
          </Text>
        )}
        {conflict && file !== null && (
          <Alert color="orange" title="Someone saved this file meanwhile">
            <Stack gap="xs">
              <Text size="sm">
                {file.path} has a newer revision than the one your text is based on. Reload it (your
                changes are discarded) or save your text as a new file.
              </Text>
              <Group align="flex-end">
                <Button variant="default" onClick={() => void load(file.path)} disabled={saving}>
                  Reload the file
                </Button>
                <TextInput
                  label="New file"
                  value={copyName}
                  onChange={(event) => setCopyName(event.currentTarget.value)}
                  error={copyNameError}
                  style={{ flex: 1 }}
                />
                <Button
                  onClick={() => void saveCopy()}
                  loading={saving}
                  disabled={copyNameError !== null}
                >
                  Save as
                </Button>
              </Group>
            </Stack>
          </Alert>
        )}
        {saveError && <Alert color="red">{saveError}</Alert>}
        {notice && !dirty && (
          <Text size="sm" c="teal">
            {notice}
          </Text>
        )}
        <Group justify="flex-end">
          <Button
            variant="default"
            disabled={!dirty || saving}
            onClick={() => file !== null && setText(file.saved)}
          >
            Revert
          </Button>
          <Button onClick={() => void apply()} disabled={!canApply} loading={saving && !conflict}>
            Apply
          </Button>
        </Group>
      </Stack>
    </Modal>
  );
}

/** Under the editor: the errors of the text, its counts, or that it is being checked. */
function CheckReport({ check }: { check: Check | null }) {
  if (check === null) {
    return (
      <Text size="sm" c="dimmed">
        Checking…
      </Text>
    );
  }
  if ("refused" in check) {
    return <Alert color="yellow">Could not check the text: {check.refused}</Alert>;
  }
  const { answer } = check;
  if (answer.ok) {
    return (
      <Text size="sm" c="dimmed" data-testid="text-summary">
        {answer.summary === null ? "No errors." : `No errors. ${summaryText(answer.summary)}`}
      </Text>
    );
  }
  return (
    <List size="sm" c="red" data-testid="text-errors">
      {answer.errors.map((error, index) => (
        <List.Item key={index}>{errorLabel(error)}</List.Item>
      ))}
    </List>
  );
}
