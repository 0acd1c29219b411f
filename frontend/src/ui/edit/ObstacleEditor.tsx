/**
 * Editing an obstacle of the environment: its placement by the gizmo or by numbers (position,
 * Euler angles in degrees), its color in the file, a copy of it, or deleting it. While the gizmo
 * drags it, the backend checks the robots against it where it is (live collision): along the
 * whole path when one is shown (the timeline's red marks follow), else where the robots stand.
 * A moving obstacle shown with a path gets a path of its own instead (ObstacleMotion): the
 * gizmo then moves it at the path's frame, and the numbers place it at rest.
 */
import { ColorInput, Group, NumberInput, Stack, Switch, Text, Title } from "@mantine/core";
import { useEffect, useMemo, useState } from "react";
import type { MultiBody, Transform } from "@vizmo/shared-schema";
import { checkCollision, checkPathWith, type Overlay } from "../../api/edits";
import { API, errorText, send } from "../../api/http";
import type { LoadedScene, PathValidity } from "../../api/workspace";
import {
  baseBodies,
  duplicateMultibody,
  moveMultibody,
  movedMultibody,
  nameOf,
  placeMultibody,
  recolorMultibody,
  removeMultibody,
  setMoving,
} from "../../edit/commands";
import { byuText } from "../../edit/robotModel";
import { scaledMesh, scaledName, type Factors } from "../../edit/scaleMesh";
import { bodiesNamed, deletionShiftsPath, standingConfigs } from "../../edit/sceneBodies";
import { LatestThrottle } from "../../edit/throttle";
import { hexToRgb, rgbToHex } from "../../scene/colors";
import type { GizmoMode } from "../../scene/gizmo";
import type { Viewer } from "../../scene/viewer";
import { Act, GizmoModes } from "./Act";
import { relativeTo } from "./EnvironmentEditor";
import { ObstacleMotion } from "./ObstacleMotion";
import type { Editing } from "./useEditing";

const DEGREES = 180 / Math.PI;

type Checked = { kind: "path"; validity: PathValidity } | { kind: "pose"; colliding: number[] };

/** Uploads scaled copies of a multibody's meshes next to the environment; the multibody
 * naming them. */
async function scaled(
  scene: LoadedScene,
  multibody: MultiBody,
  factors: Factors,
  taken: readonly string[],
): Promise<MultiBody> {
  const env = scene.files.env;
  const folder = env.includes("/") ? env.slice(0, env.lastIndexOf("/")) : "";
  const names = new Map<string, string>();
  const form = new FormData();
  form.append("folder", folder);
  form.append("message", "scale an obstacle");
  for (const body of multibody.bodies) {
    const mesh = scene.meshes.get(body.mesh);
    if (mesh === undefined || names.has(body.mesh)) continue;
    const name = scaledName(body.mesh, factors, [...taken, ...names.values()]);
    names.set(body.mesh, name);
    form.append("files", new Blob([byuText(scaledMesh(mesh, factors))]), name);
  }
  await send("POST", `${API}/workspaces/${encodeURIComponent(scene.workspace)}/files`, {
    body: form,
  });
  const bodies = multibody.bodies.map((b) => ({ ...b, mesh: names.get(b.mesh) ?? b.mesh }));
  return { ...multibody, bodies };
}

export function ObstacleEditor({
  viewer,
  scene,
  editing,
  index,
  liveCollision,
  onPathValidity,
  paths,
  frame,
  playing,
}: {
  viewer: Viewer;
  scene: LoadedScene;
  editing: Editing;
  /** The multibody's index in the environment. */
  index: number;
  liveCollision: boolean;
  /** The path's frame shown, and whether it plays (a moving obstacle is moved at a frame). */
  frame: number;
  playing: boolean;
  /** The path checked against the obstacle where it is dragged (null: back to the saved one). */
  onPathValidity: (validity: PathValidity | null) => void;
  /** The workspace's files (scaled meshes get names none of them has). */
  paths: readonly string[];
}) {
  const [factors, setFactors] = useState<Factors>([1, 1, 1]);
  const [scaling, setScaling] = useState(false);
  const env = editing.environment;
  const multibody: MultiBody | undefined = env?.multibodies?.[index];
  const file = scene.files.env;
  const [mode, setMode] = useState<GizmoMode | "off">("translate");
  const [failed, setFailed] = useState<string | null>(null);
  const described = scene.document.multibodies[index];
  const sceneBodies = described?.bodies ?? [];
  const shownPath = scene.document.path;
  /** Moved along a path of its own (ObstacleMotion has the gizmo). */
  const withMotion =
    multibody?.moving === true &&
    described?.obstacle != null &&
    Boolean(scene.files.path) &&
    shownPath !== null &&
    !shownPath.link_poses;
  const moved = shownPath?.obstacles.includes(described?.obstacle ?? -1) ?? false;
  const shifts = deletionShiftsPath(scene.document, index);

  const throttle = useMemo(() => {
    const document = scene.document;
    const withPath = document.path !== null && !document.path.link_poses;
    return new LatestThrottle<Overlay, Checked>(
      async (overlay) => {
        if (withPath) {
          const validity = await checkPathWith(scene.workspace, scene.files, overlay);
          return { kind: "path", validity };
        }
        const robots = standingConfigs(document);
        if (Object.keys(robots).length === 0) return { kind: "pose", colliding: [] };
        const checked = await checkCollision(scene.workspace, file, robots, overlay);
        const names = (checked.collisions ?? []).flat(2).filter((n) => n !== "boundary");
        return { kind: "pose", colliding: bodiesNamed(document, names) };
      },
      (checked) => {
        setFailed(null);
        if (checked.kind === "path") onPathValidity(checked.validity);
        else viewer.setEditColliding(checked.colliding);
      },
      (e) => setFailed(errorText(e)),
    );
  }, [viewer, scene, file, onPathValidity]);

  // Where things stand now (the obstacle's edits applied): red if it collides already.
  useEffect(() => {
    if (liveCollision) throttle.ask({});
    return () => {
      throttle.cancel();
      viewer.setEditColliding(null);
    };
  }, [viewer, throttle, liveCollision]);

  useEffect(() => {
    if (withMotion) return;
    if (multibody === undefined || env === null || mode === "off") {
      viewer.detachGizmo();
      return;
    }
    viewer.attachGizmo(sceneBodies, mode, {
      change: (delta) => {
        if (liveCollision) throttle.ask({ [String(index)]: movedMultibody(multibody, delta) });
      },
      commit: (delta) => {
        throttle.cancel();
        void editing.run(moveMultibody(env, file, index, delta));
      },
    });
    return () => viewer.detachGizmo();
  }, [
    viewer,
    env,
    multibody,
    mode,
    index,
    file,
    liveCollision,
    throttle,
    sceneBodies.join(","),
    withMotion,
  ]);

  if (env === null || multibody === undefined)
    return <Text size="xs">Loading the environment…</Text>;
  const first = multibody.bodies[baseBodies(multibody)[0] ?? 0];
  const transform: Transform = first?.transform ?? { position: [0, 0, 0], rotation: [0, 0, 0] };
  const place = (axis: "position" | "rotation", k: number, typed: number) => {
    const next: Transform = {
      position: [...transform.position],
      rotation: [...transform.rotation],
    };
    next[axis][k] = axis === "rotation" ? typed / DEGREES : typed;
    void editing.run(placeMultibody(env, file, index, next));
  };
  const color = first?.color ?? [0.6, 0.6, 0.6, 1];
  const size = scene.document.bounds;
  const step = Math.max(...size[1]!.map((hi, k) => hi - size[0]![k]!)) / 10 || 1;
  return (
    <Stack gap="xs" data-testid="obstacle-editor">
      <Title order={6}>Edit {nameOf(multibody, index)}</Title>
      <GizmoModes mode={mode} onMode={setMode} />
      <Switch
        size="xs"
        label={moved ? "moving (its path moves it: clear that to make it static)" : "moving"}
        checked={multibody.moving}
        disabled={moved}
        onChange={(e) => void editing.run(setMoving(env, file, index, e.currentTarget.checked))}
      />
      {withMotion && (
        <ObstacleMotion
          viewer={viewer}
          scene={scene}
          editing={editing}
          index={index}
          rest={transform}
          frame={frame}
          playing={playing}
          mode={mode}
          liveCollision={liveCollision}
        />
      )}
      {withMotion && (
        <Text size="xs" fw={600}>
          At rest
        </Text>
      )}
      {multibody.moving && !withMotion && (
        <Text size="xs" c="dimmed">
          Open a path to give it a path of its own, played with the robots&apos;.
        </Text>
      )}
      {(["position", "rotation"] as const).map((axis) => (
        <Group gap={4} key={axis} wrap="nowrap">
          <Text size="xs" w={56}>
            {axis === "position" ? "position" : "angles °"}
          </Text>
          {[0, 1, 2].map((k) => {
            const value = axis === "rotation" ? transform[axis][k]! * DEGREES : transform[axis][k]!;
            return (
              <NumberInput
                key={`${axis}${k}-${value}`}
                size="xs"
                aria-label={`${axis} ${"xyz"[k]}`}
                defaultValue={Number(value.toFixed(4))}
                decimalScale={4}
                onBlur={(e) => {
                  const typed = Number.parseFloat(e.currentTarget.value);
                  if (Number.isFinite(typed) && typed !== Number(value.toFixed(4)))
                    place(axis, k, typed);
                }}
                onKeyDown={(e) => e.key === "Enter" && e.currentTarget.blur()}
                style={{ flex: 1 }}
              />
            );
          })}
        </Group>
      ))}
      <ColorInput
        size="xs"
        label="color in the file"
        value={rgbToHex([color[0], color[1], color[2]])}
        onChangeEnd={(hex) => {
          if (!/^#[0-9a-f]{6}$/i.test(hex)) return;
          const [r, g, b] = hexToRgb(hex);
          void editing.run(recolorMultibody(env, file, index, [r, g, b, color[3]]));
        }}
      />
      <Group gap={4} wrap="nowrap">
        <Text size="xs" w={56}>
          scale
        </Text>
        {factors.map((f, k) => (
          <NumberInput
            key={k}
            size="xs"
            aria-label={`scale ${"xyz"[k]}`}
            value={f}
            decimalScale={3}
            onChange={(v) => {
              const next = [...factors] as Factors;
              next[k] = typeof v === "number" ? v : Number.parseFloat(v) || 1;
              setFactors(next);
            }}
            style={{ flex: 1 }}
          />
        ))}
        <Act
          disabled={scaling || factors.every((f) => f === 1) || factors.some((f) => f === 0)}
          onClick={() => {
            const taken = paths.map((p) => relativeTo(file, p));
            setScaling(true);
            scaled(scene, multibody, factors, taken)
              .then((grown) => {
                setFactors([1, 1, 1]);
                // Only the meshes change: the rest as the newest model has it.
                const now = editing.environment?.multibodies?.[index] ?? multibody;
                const bodies = now.bodies.map((b, i) => ({
                  ...b,
                  mesh: grown.bodies[i]?.mesh ?? b.mesh,
                }));
                const label = `scale ${nameOf(multibody, index)} ×${factors.join(" ×")}`;
                return editing.run({
                  label,
                  file,
                  edit: {
                    op: "put_multibody",
                    index,
                    multibody: { ...now, bodies },
                    insert: false,
                  },
                });
              })
              .catch((e: unknown) => setFailed(errorText(e)))
              .finally(() => setScaling(false));
          }}
        >
          Scale
        </Act>
      </Group>
      <Group gap="xs">
        <Act onClick={() => void editing.run(duplicateMultibody(env, file, index, [step, 0, 0]))}>
          Duplicate
        </Act>
        <Act
          danger
          disabled={shifts}
          onClick={() => void editing.run(removeMultibody(env, file, index))}
        >
          Delete
        </Act>
      </Group>
      {shifts && (
        <Text size="xs" c="dimmed">
          The path moves obstacles by their order: clear their paths to delete this one.
        </Text>
      )}
      {failed && (
        <Text size="xs" c="red">
          {failed}
        </Text>
      )}
    </Stack>
  );
}
