/** The animation bar: first, step back, reverse, play/pause, step, last; scrub; speed; loop;
 * go to a frame; colliding frames marked red under the slider. */
import { ActionIcon, Group, NumberInput, Slider, Switch, Text, Tooltip } from "@mantine/core";
import { useMemo, useState } from "react";
import type { PathValidity } from "../api/workspace";
import type { Viewer } from "../scene/viewer";
import { collidingRuns, spanPercent } from "./collisionMarks";
import { Icon, type IconName } from "./icons";

interface Props {
  viewer: Viewer | null;
  frames: number;
  frame: number;
  playing: boolean;
  validity: PathValidity | null;
}

function Control({
  label,
  onClick,
  icon,
  disabled,
}: {
  label: string;
  onClick: () => void;
  icon: IconName;
  disabled: boolean;
}) {
  return (
    <Tooltip label={label}>
      <ActionIcon variant="default" aria-label={label} onClick={onClick} disabled={disabled}>
        <Icon name={icon} />
      </ActionIcon>
    </Tooltip>
  );
}

export function Timeline({ viewer, frames, frame, playing, validity }: Props) {
  const [fps, setFps] = useState(30);
  const [loop, setLoop] = useState(false);
  const runs = useMemo(
    () => (validity && validity.frames === frames ? collidingRuns(validity.valid) : []),
    [validity, frames],
  );
  const none = frames < 2 || viewer === null;
  const control = (change: Parameters<Viewer["control"]>[0]) => viewer?.control(change);
  return (
    <Group gap="xs" px="xs" py={4} wrap="nowrap" data-testid="timeline">
      <Control
        label="First frame"
        icon="first"
        disabled={none}
        onClick={() => control((p) => p.first())}
      />
      <Control
        label="Step back"
        icon="back"
        disabled={none}
        onClick={() => control((p) => p.step(-1))}
      />
      <Control
        label="Play in reverse"
        icon="reverse"
        disabled={none}
        onClick={() => control((p) => p.play(-1))}
      />
      <Control
        label={playing ? "Pause" : "Play"}
        icon={playing ? "pause" : "play"}
        disabled={none}
        onClick={() => control((p) => (playing ? p.pause() : p.play(1)))}
      />
      <Control
        label="Step forward"
        icon="forward"
        disabled={none}
        onClick={() => control((p) => p.step(1))}
      />
      <Control
        label="Last frame"
        icon="last"
        disabled={none}
        onClick={() => control((p) => p.end())}
      />
      <div style={{ flex: 1, minWidth: 120 }}>
        <Slider
          thumbLabel="Frame"
          min={0}
          max={Math.max(frames - 1, 0)}
          value={Math.min(frame, Math.max(frames - 1, 0))}
          disabled={none}
          label={(v) => `frame ${v}`}
          onChange={(v) => control((p) => (p.pause(), p.go(v)))}
          size="sm"
        />
        <div
          className="vizmo-timeline-marks"
          data-testid="collision-marks"
          data-count={runs.length}
        >
          {runs.map((span) => {
            const { left, width } = spanPercent(span, frames);
            return (
              <span
                key={span.first}
                style={{ left: `${left}%`, width: `${width}%` }}
                title={`colliding: frames ${span.first}–${span.last}`}
              />
            );
          })}
        </div>
      </div>
      <Text size="xs" w={90} ta="right">
        {frames > 0 ? `${frame + 1} / ${frames}` : "no path"}
      </Text>
      <NumberInput
        size="xs"
        w={90}
        aria-label="Go to frame"
        placeholder="go to"
        min={1}
        max={Math.max(frames, 1)}
        disabled={none}
        onKeyDown={(e) => {
          if (e.key === "Enter") control((p) => p.go(Number(e.currentTarget.value) - 1));
        }}
      />
      <NumberInput
        size="xs"
        w={80}
        aria-label="Speed (frames per second)"
        suffix=" fps"
        min={0.1}
        max={1000}
        value={fps}
        onChange={(v) => {
          if (typeof v !== "number") return;
          setFps(v);
          control((p) => p.setSpeed(v));
        }}
      />
      <Switch
        size="xs"
        label="Loop"
        checked={loop}
        onChange={(e) => {
          const on = e.currentTarget.checked;
          setLoop(on);
          control((p) => p.setLoop(on));
        }}
      />
    </Group>
  );
}
