/** Choose the environment, roadmap, path and query to show; choosing an environment pairs the
 * files of the same base name, as Vizmo did. */
import { Button, Group, Modal, Select, Stack } from "@mantine/core";
import { useEffect, useMemo, useState } from "react";
import type { Opened, SceneFiles } from "../api/workspace";
import { pairedWith, sceneChoices, type SceneRole, type Selection } from "./pairing";

interface Props {
  opened: boolean;
  onClose: () => void;
  paths: string[];
  current: SceneFiles | null;
  onOpen: (opened: Opened) => void;
}

const LABELS: Record<SceneRole, string> = {
  env: "Environment",
  map: "Roadmap",
  path: "Path",
  query: "Query",
};

export function OpenDialog({ opened, onClose, paths, current, onOpen }: Props) {
  const choices = useMemo(() => sceneChoices(paths), [paths]);
  const [chosen, setChosen] = useState<Selection>({
    env: null,
    map: null,
    path: null,
    query: null,
  });
  useEffect(() => {
    if (opened) {
      setChosen({
        env: current?.env ?? null,
        map: current?.map ?? null,
        path: current?.path ?? null,
        query: current?.query ?? null,
      });
    }
  }, [opened, current]);

  const pick = (role: SceneRole, value: string | null) => {
    if (role === "env" && value !== null) setChosen(pairedWith(value, paths));
    else setChosen((c) => ({ ...c, [role]: value }));
  };

  return (
    <Modal opened={opened} onClose={onClose} title="Open files">
      <Stack gap="xs">
        {(["env", "map", "path", "query"] as const).map((role) => (
          <Select
            key={role}
            label={LABELS[role]}
            data={choices[role]}
            value={chosen[role]}
            onChange={(v) => pick(role, v)}
            clearable={role !== "env"}
            searchable
            placeholder={choices[role].length ? "none" : "no such files"}
          />
        ))}
        <Group justify="flex-end">
          <Button
            disabled={chosen.env === null}
            onClick={() => {
              onOpen(chosen);
              onClose();
            }}
          >
            Open
          </Button>
        </Group>
      </Stack>
    </Modal>
  );
}
