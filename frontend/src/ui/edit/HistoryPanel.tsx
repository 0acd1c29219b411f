/** The edits: this user's undo and redo stacks, and everyone's edits as they came. */
import { Badge, Button, Group, Modal, ScrollArea, Stack, Text, Title } from "@mantine/core";
import type { Editing } from "./useEditing";

export function HistoryPanel({
  editing,
  opened,
  onClose,
}: {
  editing: Editing;
  opened: boolean;
  onClose: () => void;
}) {
  const { history } = editing.session;
  return (
    <Modal opened={opened} onClose={onClose} title="Edits" size="lg">
      <Stack gap="sm" data-testid="history-panel">
        <Group gap="xs">
          <Button size="compact-sm" disabled={!history.canUndo()} onClick={editing.undo}>
            Undo {history.nextUndo()?.label ?? ""}
          </Button>
          <Button
            size="compact-sm"
            variant="default"
            disabled={!history.canRedo()}
            onClick={editing.redo}
          >
            Redo {history.nextRedo()?.label ?? ""}
          </Button>
        </Group>
        <Title order={6}>Yours, newest first (undo goes down this list)</Title>
        <ScrollArea.Autosize mah={160}>
          {[...history.undoStack].reverse().map((entry, k) => (
            <Text key={k} size="xs">
              {entry.label}{" "}
              <Text span c="dimmed">
                ({entry.file})
              </Text>
            </Text>
          ))}
          {history.undoStack.length === 0 && (
            <Text size="xs" c="dimmed">
              nothing to undo
            </Text>
          )}
        </ScrollArea.Autosize>
        <Title order={6}>Everyone's, as they came</Title>
        <ScrollArea.Autosize mah={220}>
          {editing.log.map((entry) => (
            <Group key={entry.key} gap={6} wrap="nowrap">
              <Badge size="xs" variant={entry.own ? "filled" : "light"}>
                {entry.own ? "you" : (entry.actor ?? "?")}
              </Badge>
              <Text size="xs">
                {entry.label}{" "}
                <Text span c="dimmed">
                  ({entry.file})
                </Text>
              </Text>
            </Group>
          ))}
        </ScrollArea.Autosize>
      </Stack>
    </Modal>
  );
}
