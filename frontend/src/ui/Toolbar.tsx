/** The most common tasks: open and upload files, show or hide the roadmap, path and queries,
 * random colors, collision check, background, camera, snapshot, movie, C-space plot. */
import {
  ActionIcon,
  Button,
  ColorInput,
  Divider,
  Group,
  Menu,
  Popover,
  Tooltip,
} from "@mantine/core";
import type { LoadedScene } from "../api/workspace";
import type { CameraState, PresetView } from "../scene/camera";
import { hexToRgb, rgbToHex } from "../scene/colors";
import type { Viewer } from "../scene/viewer";
import { useState } from "react";
import { Icon } from "./icons";
import type { ViewOptions } from "./viewState";

export type Dialog = "open" | "upload" | "screenshot" | "movie" | "cspace";

const PRESETS: PresetView[] = ["front", "back", "left", "right", "top", "bottom", "iso"];

interface Props {
  viewer: Viewer | null;
  scene: LoadedScene | null;
  options: ViewOptions;
  onChange: (patch: Partial<ViewOptions>) => void;
  onDialog: (dialog: Dialog) => void;
  onCheck: () => void;
  checking: boolean;
}

function Toggle({
  label,
  on,
  onClick,
  disabled,
}: {
  label: string;
  on: boolean;
  onClick: () => void;
  disabled?: boolean;
}) {
  return (
    <Button
      size="compact-sm"
      variant={on ? "filled" : "default"}
      onClick={onClick}
      disabled={disabled ?? false}
      aria-pressed={on}
    >
      {label}
    </Button>
  );
}

export function Toolbar({ viewer, scene, options, onChange, onDialog, onCheck, checking }: Props) {
  const [cameras, setCameras] = useState<{ name: string; state: CameraState }[]>([]);
  const doc = scene?.document;
  const robotBodies =
    doc?.multibodies
      .filter((m) => m.robot !== null)
      .map((m) => ({ label: m.label ?? `robot ${m.robot}`, body: m.bodies[0] ?? -1 })) ?? [];

  return (
    <Group gap={4} wrap="nowrap" style={{ overflowX: "auto" }}>
      <Button size="compact-sm" variant="default" onClick={() => onDialog("open")}>
        Open
      </Button>
      <Button size="compact-sm" variant="default" onClick={() => onDialog("upload")}>
        Upload
      </Button>
      <Divider orientation="vertical" />
      <Toggle
        label="Roadmap"
        on={options.showRoadmap}
        disabled={!doc?.roadmap}
        onClick={() => onChange({ showRoadmap: !options.showRoadmap })}
      />
      <Toggle
        label="Path"
        on={options.showPath}
        disabled={!doc?.path}
        onClick={() => onChange({ showPath: !options.showPath })}
      />
      <Toggle
        label="Start/Goal"
        on={options.showQueries}
        disabled={!doc?.queries.length}
        onClick={() => onChange({ showQueries: !options.showQueries })}
      />
      <Button
        size="compact-sm"
        variant="default"
        disabled={!doc?.roadmap}
        onClick={() =>
          onChange({
            coloring: { mode: "random", seed: Math.floor(Math.random() * 2 ** 31) },
            componentColors: new Map(),
          })
        }
      >
        Random colors
      </Button>
      <Button
        size="compact-sm"
        variant="default"
        loading={checking}
        disabled={!doc?.roadmap && !doc?.path}
        onClick={onCheck}
      >
        Collision check
      </Button>
      <Popover position="bottom" withArrow>
        <Popover.Target>
          <Button size="compact-sm" variant="default">
            Background
          </Button>
        </Popover.Target>
        <Popover.Dropdown>
          <ColorInput
            label="Background"
            value={rgbToHex(options.background)}
            onChange={(hex) =>
              /^#[0-9a-f]{6}$/i.test(hex) && onChange({ background: hexToRgb(hex) })
            }
          />
        </Popover.Dropdown>
      </Popover>
      <Divider orientation="vertical" />
      <Tooltip label="Reset the camera">
        <Button size="compact-sm" variant="default" onClick={() => viewer?.resetCamera()}>
          Reset camera
        </Button>
      </Tooltip>
      <Menu>
        <Menu.Target>
          <Button size="compact-sm" variant="default">
            View
          </Button>
        </Menu.Target>
        <Menu.Dropdown>
          <Menu.Item onClick={() => viewer?.fitCamera()}>Fit to scene</Menu.Item>
          <Menu.Label>Preset views</Menu.Label>
          {PRESETS.map((view) => (
            <Menu.Item key={view} onClick={() => viewer?.presetView(view)}>
              {view}
            </Menu.Item>
          ))}
          <Menu.Divider />
          <Menu.Item
            onClick={() =>
              viewer &&
              setCameras((list) => [
                ...list,
                { name: `camera ${list.length + 1}`, state: viewer.camera().state() },
              ])
            }
          >
            Save this camera
          </Menu.Item>
          {cameras.map((c) => (
            <Menu.Item key={c.name} onClick={() => viewer?.restoreCamera(c.state)}>
              {c.name}
            </Menu.Item>
          ))}
          <Menu.Divider />
          <Menu.Label>Camera on a robot</Menu.Label>
          {robotBodies.map((r) => (
            <Menu.Item key={r.body} onClick={() => viewer?.mountCamera(r.body)}>
              Follow {r.label}
            </Menu.Item>
          ))}
          <Menu.Item onClick={() => viewer?.mountCamera(-1)}>Free camera</Menu.Item>
        </Menu.Dropdown>
      </Menu>
      <Divider orientation="vertical" />
      <Button size="compact-sm" variant="default" onClick={() => onDialog("screenshot")}>
        Snapshot
      </Button>
      <Button
        size="compact-sm"
        variant="default"
        disabled={!doc?.path}
        onClick={() => onDialog("movie")}
      >
        Movie
      </Button>
      <Button
        size="compact-sm"
        variant="default"
        disabled={!doc?.roadmap}
        onClick={() => onDialog("cspace")}
      >
        C-space
      </Button>
      <ActionIcon
        variant="subtle"
        aria-label="Show labels"
        aria-pressed={options.showHud}
        onClick={() => onChange({ showHud: !options.showHud })}
      >
        <Icon name="info" />
      </ActionIcon>
    </Group>
  );
}
