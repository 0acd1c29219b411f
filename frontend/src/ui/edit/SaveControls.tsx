/**
 * Saving: each shown file with unsaved edits can be saved as its next revision (in the file's
 * own variant or the current syntax), saved under a new name, or its edits discarded. A save
 * the server refuses as stale (409: the file changed meanwhile) opens the conflict dialog:
 * drop the edits and show the file as it is now, or keep them in a new file. Nothing is lost.
 */
import { Alert, Button, Group, Menu, Modal, Stack, Switch, Text, TextInput } from "@mantine/core";
import { useState } from "react";
import type { FileState } from "@vizmo/shared-schema";
import type { Editing } from "./useEditing";

/** A free name next to `path`: name-edited.ext, name-edited-2.ext, ... */
export function copyName(path: string, taken: readonly string[]): string {
  const dot = path.lastIndexOf(".");
  const [stem, ext] =
    dot > path.lastIndexOf("/") ? [path.slice(0, dot), path.slice(dot)] : [path, ""];
  for (let k = 1; ; k++) {
    const name = `${stem}-edited${k === 1 ? "" : `-${k}`}${ext}`;
    if (!taken.includes(name)) return name;
  }
}

export function SaveMenu({
  editing,
  states,
  onSaveAs,
}: {
  editing: Editing;
  states: readonly FileState[];
  onSaveAs: (target: SaveAsTarget) => void;
}) {
  const [own, setOwn] = useState(true);
  const edited = states.filter((s) => s.edits > 0);
  const variant = own ? "own" : "current";
  return (
    <Menu shadow="md" position="bottom-start" closeOnItemClick>
      <Menu.Target>
        <Button
          size="compact-sm"
          variant={edited.length ? "filled" : "default"}
          data-testid="save-menu"
        >
          Save{edited.length ? ` (${edited.reduce((n, s) => n + s.edits, 0)})` : ""}
        </Button>
      </Menu.Target>
      <Menu.Dropdown>
        {states.map((state) => (
          <Menu.Item
            key={`save-${state.path}`}
            onClick={() => void editing.save(state.path, { variant })}
            rightSection={
              <Text size="xs" c="dimmed">
                {state.edits ? `${state.edits} edit${state.edits === 1 ? "" : "s"}` : "saved"}
                {state.stale ? ", changed on the server" : ""}
              </Text>
            }
          >
            Save {state.path}
          </Menu.Item>
        ))}
        <Menu.Divider />
        {states.map((state) => (
          <Menu.Item key={`as-${state.path}`} onClick={() => onSaveAs({ path: state.path })}>
            Save {state.path} as…
          </Menu.Item>
        ))}
        {edited.length > 0 && <Menu.Divider />}
        {edited.map((state) => (
          <Menu.Item
            key={`drop-${state.path}`}
            color="red"
            onClick={() => void editing.discard(state.path)}
          >
            Discard the edits of {state.path}
          </Menu.Item>
        ))}
        <Menu.Divider />
        <Menu.Item closeMenuOnClick={false}>
          <Switch
            size="xs"
            label="write in the file's own format variant"
            checked={own}
            onChange={(e) => setOwn(e.currentTarget.checked)}
          />
        </Menu.Item>
      </Menu.Dropdown>
    </Menu>
  );
}

/** What "save as" writes: a file (its draft), or some components of a roadmap. */
export interface SaveAsTarget {
  path: string;
  components?: number[];
}

export function SaveAsDialog({
  editing,
  target,
  taken,
  onClose,
}: {
  editing: Editing;
  target: SaveAsTarget | null;
  taken: readonly string[];
  onClose: () => void;
}) {
  const path = target?.path ?? null;
  const [name, setName] = useState("");
  const [busy, setBusy] = useState(false);
  const suggested = path === null ? "" : copyName(path, taken);
  const chosen = name || suggested;
  const exists = taken.includes(chosen);
  return (
    <Modal
      opened={path !== null}
      onClose={onClose}
      title={
        target?.components
          ? `Save component${target.components.length > 1 ? "s" : ""} ${target.components.join(", ")} of ${path} as`
          : `Save ${path ?? ""} as`
      }
    >
      <Stack gap="sm" data-testid="save-as">
        <TextInput
          label="new file"
          aria-label="new file name"
          value={chosen}
          onChange={(e) => setName(e.currentTarget.value)}
          error={exists ? "a file of this name exists" : null}
        />
        <Group justify="flex-end">
          <Button
            loading={busy}
            disabled={exists || chosen === ""}
            onClick={async () => {
              if (path === null) return;
              setBusy(true);
              const saved = await editing.save(path, {
                saveAs: chosen,
                variant: "own",
                ...(target?.components ? { components: target.components } : {}),
              });
              setBusy(false);
              if (saved) {
                setName("");
                onClose();
              }
            }}
          >
            Save
          </Button>
        </Group>
      </Stack>
    </Modal>
  );
}

export function ConflictDialog({
  editing,
  onSaveAs,
}: {
  editing: Editing;
  onSaveAs: (target: SaveAsTarget) => void;
}) {
  const conflict = editing.conflict;
  return (
    <Modal
      opened={conflict !== null}
      onClose={editing.clearConflict}
      title="The file changed meanwhile"
    >
      {conflict && (
        <Stack gap="sm" data-testid="conflict-dialog">
          <Alert color="orange">
            {conflict.path} has a newer revision than the one your edits start from, so saving would
            overwrite it. ({conflict.message})
          </Alert>
          <Group justify="flex-end">
            <Button
              variant="default"
              onClick={() => {
                editing.clearConflict();
                void editing.discard(conflict.path);
              }}
            >
              Reload the file (drop the edits)
            </Button>
            <Button
              onClick={() => {
                editing.clearConflict();
                onSaveAs({ path: conflict.path });
              }}
            >
              Save the edits as a new file
            </Button>
          </Group>
        </Stack>
      )}
    </Modal>
  );
}
