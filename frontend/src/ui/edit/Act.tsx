/** The small buttons of the edit panels: an action, a dangerous one (red) or a plain one. */
import { Button, SegmentedControl } from "@mantine/core";
import type { ReactNode } from "react";
import type { GizmoMode } from "../../scene/gizmo";

export function Act({
  children,
  onClick,
  danger = false,
  primary = false,
  disabled = false,
  testId,
}: {
  children: ReactNode;
  onClick: () => void;
  danger?: boolean;
  primary?: boolean;
  disabled?: boolean;
  testId?: string;
}) {
  return (
    <Button
      data-testid={testId}
      size="compact-xs"
      variant={danger ? "light" : primary ? "filled" : "default"}
      color={danger ? "red" : undefined}
      disabled={disabled}
      onClick={onClick}
    >
      {children}
    </Button>
  );
}

/** What the gizmo does: move, turn, or nothing (then picking under it is easier). */
export function GizmoModes({
  mode,
  onMode,
}: {
  mode: GizmoMode | "off";
  onMode: (mode: GizmoMode | "off") => void;
}) {
  return (
    <SegmentedControl
      size="xs"
      value={mode}
      onChange={(v) => onMode(v as GizmoMode | "off")}
      data={[
        { value: "translate", label: "Move" },
        { value: "rotate", label: "Turn" },
        { value: "off", label: "No gizmo" },
      ]}
    />
  );
}
