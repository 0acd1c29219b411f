/**
 * Editing one robot configuration (the robot's pose, a roadmap node, a path frame or a query
 * waypoint): a field per DOF and the gizmo on the robot's base. As it changes the backend
 * places the robot (kinematics) and, with live collision on, checks it: at most 30 checks a
 * second while dragging, the colliding bodies red and the pairs listed. `onCommit` gets the
 * configuration settled on (a released drag or slider, a typed number): one edit.
 */
import { Stack, Text } from "@mantine/core";
import { useEffect, useMemo, useRef, useState } from "react";
import type { SceneDof } from "@vizmo/shared-schema";
import { checkCollision, type ConfigRows } from "../../api/edits";
import { errorText } from "../../api/http";
import { robotPoses, type BodyPoses } from "../../api/poses";
import type { LoadedScene } from "../../api/workspace";
import { baseMatrix, gizmoAxes, hasFreeBase, movedBase } from "../../edit/transforms";
import { bodiesNamed, robotMultibody, standingConfigs } from "../../edit/sceneBodies";
import { LatestThrottle } from "../../edit/throttle";
import type { GizmoMode } from "../../scene/gizmo";
import type { Viewer } from "../../scene/viewer";
import { GizmoModes } from "./Act";
import { CollisionBadges } from "./CollisionBadges";
import { DofFields } from "./DofFields";

interface Check {
  poses: BodyPoses;
  pairs: [string, string][] | null;
}

export function ConfigEditor({
  viewer,
  scene,
  robot,
  value,
  liveCollision,
  onCommit,
  disabled = false,
  focused = [],
  obstacles = {},
}: {
  viewer: Viewer;
  scene: LoadedScene;
  robot: number;
  value: readonly number[];
  liveCollision: boolean;
  onCommit: (config: number[]) => void;
  disabled?: boolean;
  /** DOFs to point out, by name (the joint of a picked link). */
  focused?: readonly string[];
  /** Where moving obstacles stand for the check (a path frame's), else at rest. */
  obstacles?: ConfigRows;
}) {
  const document = scene.document;
  const multibody = robotMultibody(document, robot);
  const dofs: readonly SceneDof[] = multibody?.dofs ?? [];
  const [shown, setShown] = useState<number[]>([...value]);
  const [pairs, setPairs] = useState<[string, string][] | null>(null);
  const [failed, setFailed] = useState<string | null>(null);
  const [mode, setMode] = useState<GizmoMode | "off">("translate");
  const valueKey = value.join(",");
  useEffect(() => setShown([...value]), [valueKey]);

  const throttle = useMemo(() => {
    const others = standingConfigs(document);
    return new LatestThrottle<number[], Check>(
      async (config) => {
        const [poses, checked] = await Promise.all([
          robotPoses(scene.workspace, scene.files.env, document, robot, [config]),
          liveCollision
            ? checkCollision(
                scene.workspace,
                scene.files.env,
                { ...others, [String(robot)]: [config] },
                {},
                obstacles,
              )
            : Promise.resolve(null),
        ]);
        return { poses, pairs: checked === null ? null : (checked.collisions?.[0] ?? []) };
      },
      ({ poses, pairs }) => {
        setFailed(null);
        viewer.setEditPoses(poses);
        setPairs(pairs);
        viewer.setEditColliding(
          pairs === null
            ? null
            : bodiesNamed(
                document,
                pairs.flat().filter((n) => n !== "boundary"),
              ),
        );
      },
      (e) => setFailed(errorText(e)),
    );
  }, [viewer, scene, document, robot, liveCollision, JSON.stringify(obstacles)]);

  // Draw (and check) the configuration shown; back to the scene's poses when done.
  useEffect(() => {
    throttle.ask(shown);
  }, [throttle, shown]);
  useEffect(
    () => () => {
      throttle.cancel();
      viewer.setEditPoses(null);
      viewer.setEditColliding(null);
    },
    [throttle, viewer],
  );

  const commit = useRef(onCommit);
  commit.current = onCommit;
  const start = useRef<number[]>(shown);
  start.current = shown;
  const free = hasFreeBase(dofs);
  const bodies = multibody?.bodies ?? [];
  useEffect(() => {
    if (!free || mode === "off" || disabled || bodies.length === 0) {
      viewer.detachGizmo();
      return;
    }
    // The configuration a drag started from (taken at its first move).
    let from: number[] | null = null;
    viewer.attachGizmo(bodies, mode, {
      axes: gizmoAxes(dofs),
      anchor: baseMatrix(dofs, start.current),
      change: (delta) => {
        from ??= start.current;
        throttle.ask(movedBase(dofs, from, delta));
      },
      commit: (delta) => {
        const moved = movedBase(dofs, from ?? start.current, delta);
        from = null;
        setShown(moved);
        commit.current(moved);
      },
    });
    return () => viewer.detachGizmo();
  }, [viewer, throttle, free, mode, disabled, valueKey, bodies.join(","), dofs]);

  return (
    <Stack gap="xs" data-testid="config-editor">
      {free && <GizmoModes mode={mode} onMode={setMode} />}
      <DofFields
        dofs={dofs}
        values={shown}
        disabled={disabled}
        focused={focused}
        onChange={(next, final) => {
          setShown(next);
          if (final) onCommit(next);
        }}
      />
      {liveCollision && pairs !== null && <CollisionBadges pairs={pairs} testId="live-collision" />}
      {failed && (
        <Text size="xs" c="red">
          {failed}
        </Text>
      )}
    </Stack>
  );
}
