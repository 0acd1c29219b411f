/** The editing row of the toolbar: undo, redo, the history, saving; box selection and live
 * collision; the text editor, the planner, building a robot; and who else is here. */
import { Avatar, Button, Divider, Group, Tooltip } from "@mantine/core";
import type { FileState } from "@vizmo/shared-schema";
import { SaveMenu, type SaveAsTarget } from "./SaveControls";
import type { Editing } from "./useEditing";

export interface Present {
  username: string;
  /** What they have selected, in words (null: nothing said yet). */
  selection: string | null;
}

export type EditDialog = "history" | "text" | "planner" | "robot";

export function EditToolbar({
  editing,
  states,
  boxSelect,
  onBoxSelect,
  liveCollision,
  onLiveCollision,
  onDialog,
  onSaveAs,
  present,
  me,
}: {
  editing: Editing;
  states: readonly FileState[];
  boxSelect: boolean;
  onBoxSelect: (on: boolean) => void;
  liveCollision: boolean;
  onLiveCollision: (on: boolean) => void;
  onDialog: (dialog: EditDialog) => void;
  onSaveAs: (target: SaveAsTarget) => void;
  present: readonly Present[];
  me: string | null;
}) {
  const { history } = editing.session;
  return (
    <Group
      gap={4}
      wrap="nowrap"
      px="xs"
      pb={4}
      style={{ overflowX: "auto" }}
      data-testid="edit-toolbar"
    >
      {editing.canEdit && (
        <>
          <Tooltip label={`Undo ${history.nextUndo()?.label ?? ""} (Ctrl+Z)`}>
            <Button
              size="compact-sm"
              variant="default"
              disabled={!history.canUndo()}
              onClick={editing.undo}
            >
              Undo
            </Button>
          </Tooltip>
          <Tooltip label={`Redo ${history.nextRedo()?.label ?? ""} (Ctrl+Shift+Z)`}>
            <Button
              size="compact-sm"
              variant="default"
              disabled={!history.canRedo()}
              onClick={editing.redo}
            >
              Redo
            </Button>
          </Tooltip>
          <Button size="compact-sm" variant="default" onClick={() => onDialog("history")}>
            History
          </Button>
          <SaveMenu editing={editing} states={states} onSaveAs={onSaveAs} />
          <Divider orientation="vertical" />
        </>
      )}
      <Button
        size="compact-sm"
        variant={boxSelect ? "filled" : "default"}
        aria-pressed={boxSelect}
        onClick={() => onBoxSelect(!boxSelect)}
      >
        Box select
      </Button>
      <Button
        size="compact-sm"
        variant={liveCollision ? "filled" : "default"}
        aria-pressed={liveCollision}
        onClick={() => onLiveCollision(!liveCollision)}
      >
        Live collision
      </Button>
      <Divider orientation="vertical" />
      <Button size="compact-sm" variant="default" onClick={() => onDialog("text")}>
        Text
      </Button>
      {editing.canEdit && (
        <>
          <Button size="compact-sm" variant="default" onClick={() => onDialog("planner")}>
            Plan
          </Button>
          <Button size="compact-sm" variant="default" onClick={() => onDialog("robot")}>
            Build robot
          </Button>
        </>
      )}
      <Divider orientation="vertical" />
      <Avatar.Group data-testid="present">
        {present.map((p) => (
          <Tooltip
            key={p.username}
            label={`${p.username}${p.username === me ? " (you)" : ""}${p.selection ? `: ${p.selection}` : ""}`}
          >
            <Avatar
              size="sm"
              color={p.username === me ? "blue" : "grape"}
              name={p.username}
              data-user={p.username}
            >
              {p.username.slice(0, 2).toUpperCase()}
            </Avatar>
          </Tooltip>
        ))}
      </Avatar.Group>
    </Group>
  );
}
