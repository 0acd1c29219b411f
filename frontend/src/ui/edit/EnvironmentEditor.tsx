/**
 * Editing the environment as a whole: adding an obstacle from one of the workspace's meshes,
 * the bounding box (typed, fitted to the scene, or removed), and building a robot.
 */
import {
  Button,
  Group,
  NumberInput,
  SegmentedControl,
  Select,
  Stack,
  Text,
  Title,
} from "@mantine/core";
import { useEffect, useState } from "react";
import * as THREE from "three";
import type { Boundary } from "@vizmo/shared-schema";
import type { LoadedScene } from "../../api/workspace";
import { addMultibody, newObstacle, setBoundary } from "../../edit/commands";
import type { Viewer } from "../../scene/viewer";
import type { Editing } from "./useEditing";

const MESHES = /\.(g|obj|stl|ply|off|glb|gltf|dae)$/i;

/** A workspace path relative to the folder of the environment file (what bodies name). */
export function relativeTo(env: string, path: string): string {
  const from = env.split("/").slice(0, -1);
  const to = path.split("/");
  let same = 0;
  while (same < from.length && same < to.length - 1 && from[same] === to[same]) same++;
  return [...from.slice(same).map(() => ".."), ...to.slice(same)].join("/");
}

export function meshFiles(paths: readonly string[]): string[] {
  return paths.filter((p) => MESHES.test(p));
}

/** A face of the box: an axis and its low (0) or high (1) end. */
type Face = { axis: number; end: 0 | 1 };

/** The box with one face moved to `value` (null when that would turn the box inside out). */
export function withFace(
  ranges: readonly [number, number][],
  face: Face,
  value: number,
): [number, number][] | null {
  const next = ranges.map((r) => [...r] as [number, number]);
  next[face.axis]![face.end] = value;
  return next[face.axis]![0] < next[face.axis]![1] ? next : null;
}

const boxOf = (ranges: readonly [number, number][], lo: readonly number[], hi: readonly number[]) =>
  [0, 1, 2].map((k) => ranges[k] ?? [lo[k]!, hi[k]!]) as [number, number][];

export function EnvironmentEditor({
  viewer,
  scene,
  editing,
  paths,
  onBuildRobot,
}: {
  viewer: Viewer;
  scene: LoadedScene;
  editing: Editing;
  paths: readonly string[];
  onBuildRobot: () => void;
}) {
  const env = editing.environment;
  const file = scene.files.env;
  const [mesh, setMesh] = useState<string | null>(null);
  const [face, setFace] = useState<string>("off");
  const document = scene.document;
  const [lo, hi] = document.bounds as [number[], number[]];
  const center: [number, number, number] = [0, 1, 2].map((k) => (lo[k]! + hi[k]!) / 2) as [
    number,
    number,
    number,
  ];
  const boundary = env?.boundary ?? null;
  const ranges: [number, number][] =
    boundary?.shape === "box" && boundary.ranges
      ? boundary.ranges
      : [0, 1, 2].map((k) => [lo[k]!, hi[k]!]);
  const setRange = (axis: number, end: 0 | 1, value: number) => {
    const next = ranges.map((r) => [...r] as [number, number]);
    next[axis]![end] = value;
    if (next[axis]![0] >= next[axis]![1]) return;
    const box: Boundary = { shape: "box", ranges: next, center: [], radius: 0 };
    void editing.run(setBoundary(file, box));
  };
  // A face of the box dragged by the gizmo along its axis; the box redrawn as it goes.
  const key = JSON.stringify(ranges);
  const boxed = boundary === null || boundary.shape === "box";
  useEffect(() => {
    if (face === "off" || env === null || !boxed) return;
    const chosen: Face = { axis: "xyz".indexOf(face[0]!), end: face[1] === "-" ? 0 : 1 };
    const box = boxOf(ranges, lo, hi);
    if (chosen.axis >= ranges.length) return;
    const centre = box.map(([a, b]) => (a + b) / 2) as [number, number, number];
    centre[chosen.axis] = box[chosen.axis]![chosen.end];
    const moved = (delta: THREE.Matrix4) =>
      withFace(ranges, chosen, centre[chosen.axis]! + delta.elements[12 + chosen.axis]!);
    viewer.attachGizmo([], "translate", {
      anchor: new THREE.Matrix4().makeTranslation(...centre),
      axes: { x: chosen.axis === 0, y: chosen.axis === 1, z: chosen.axis === 2 },
      change: (delta) => {
        const next = moved(delta);
        if (next !== null) {
          const drawn = boxOf(next, lo, hi);
          viewer.setEditBounds([drawn.map((r) => r[0]), drawn.map((r) => r[1])]);
        }
      },
      commit: (delta) => {
        const next = moved(delta);
        viewer.setEditBounds(null);
        if (next !== null)
          void editing.run(
            setBoundary(file, { shape: "box", ranges: next, center: [], radius: 0 }),
          );
      },
    });
    return () => {
      viewer.detachGizmo();
      viewer.setEditBounds(null);
    };
  }, [viewer, face, key, env === null, boxed, file]);

  if (env === null) return null;
  return (
    <Stack gap="xs" data-testid="environment-editor">
      <Title order={6}>Edit the environment</Title>
      <Group gap="xs" align="end" wrap="nowrap">
        <Select
          size="xs"
          label="add an obstacle: a mesh of the workspace"
          aria-label="obstacle mesh"
          data={meshFiles(paths)}
          value={mesh}
          onChange={setMesh}
          searchable
          style={{ flex: 1 }}
        />
        <Button
          size="xs"
          disabled={mesh === null}
          onClick={() =>
            mesh !== null &&
            void editing.run(
              addMultibody(
                env,
                file,
                newObstacle(relativeTo(file, mesh), center, [0.55, 0.6, 0.7, 1]),
                `add ${mesh.split("/").pop()}`,
              ),
            )
          }
        >
          Add
        </Button>
      </Group>
      <Text size="xs" fw={600}>
        bounding box{" "}
        {boundary === null ? "(none in the file)" : boundary.shape === "sphere" ? "(a sphere)" : ""}
      </Text>
      {(boundary === null || boundary.shape === "box") &&
        ranges.map((range, axis) => (
          <Group gap={4} key={`${axis}-${range.join(",")}`} wrap="nowrap">
            <Text size="xs" w={16}>
              {"xyz"[axis]}
            </Text>
            {([0, 1] as const).map((end) => (
              <NumberInput
                key={end}
                size="xs"
                aria-label={`boundary ${"xyz"[axis]} ${end === 0 ? "low" : "high"}`}
                defaultValue={Number(range[end].toFixed(4))}
                decimalScale={4}
                onBlur={(e) => {
                  const typed = Number.parseFloat(e.currentTarget.value);
                  if (Number.isFinite(typed) && typed !== Number(range[end].toFixed(4)))
                    setRange(axis, end, typed);
                }}
                onKeyDown={(e) => e.key === "Enter" && e.currentTarget.blur()}
                style={{ flex: 1 }}
              />
            ))}
          </Group>
        ))}
      {(boundary === null || boundary.shape === "box") && (
        <SegmentedControl
          size="xs"
          aria-label="drag a face of the box"
          value={face}
          onChange={setFace}
          data={["off", "x-", "x+", "y-", "y+", "z-", "z+"]
            .filter((f) => f === "off" || "xyz".indexOf(f[0]!) < ranges.length)
            .map((f) => ({ value: f, label: f === "off" ? "no handle" : f }))}
        />
      )}
      <Group gap="xs">
        <Button
          size="compact-xs"
          variant="default"
          onClick={() =>
            void editing.run(
              setBoundary(file, {
                shape: "box",
                ranges: [0, 1, 2].map((k) => [lo[k]!, hi[k]!] as [number, number]),
                center: [],
                radius: 0,
              }),
            )
          }
        >
          Fit to the scene
        </Button>
        <Button
          size="compact-xs"
          variant="default"
          disabled={boundary === null}
          onClick={() => void editing.run(setBoundary(file, null))}
        >
          Remove the box
        </Button>
        <Button size="compact-xs" variant="default" onClick={onBuildRobot}>
          Build a robot…
        </Button>
      </Group>
    </Stack>
  );
}
