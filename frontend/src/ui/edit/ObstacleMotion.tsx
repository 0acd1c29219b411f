/**
 * A moving obstacle's own path, played with the robots' (it lives in the path file). Pause at a
 * frame and move the obstacle, by the gizmo or its DOF fields: that frame becomes a key, and the
 * obstacle goes there in a straight line from the key before and on to the key after (see
 * edit/motion.ts). With live collision on, the robots where the path has them at this frame are
 * checked against the obstacle where it is dragged.
 */
import { Group, Stack, Text } from "@mantine/core";
import { useEffect, useMemo, useRef, useState } from "react";
import type { Transform } from "@vizmo/shared-schema";
import {
  asRows,
  checkCollision,
  getObstaclePath,
  getPathFrame,
  type ConfigRows,
} from "../../api/edits";
import { errorText } from "../../api/http";
import type { LoadedScene } from "../../api/workspace";
import { putMotion } from "../../edit/commands";
import { keyedMotion, motionKeys, poseAt, unkeyedMotion } from "../../edit/motion";
import { bodiesNamed, standingConfigs } from "../../edit/sceneBodies";
import { LatestThrottle } from "../../edit/throttle";
import { baseConfiguration, gizmoAxes, movedBase } from "../../edit/transforms";
import type { GizmoMode } from "../../scene/gizmo";
import type { Viewer } from "../../scene/viewer";
import { Act } from "./Act";
import { CollisionBadges } from "./CollisionBadges";
import { DofFields } from "./DofFields";
import type { Editing } from "./useEditing";

/** What the path has at this frame: the robots' configurations, the moving obstacles'. */
interface AtFrame {
  robots: ConfigRows;
  obstacles: ConfigRows;
}

export function ObstacleMotion({
  viewer,
  scene,
  editing,
  index,
  rest,
  frame,
  playing,
  mode,
  liveCollision,
}: {
  viewer: Viewer;
  scene: LoadedScene;
  editing: Editing;
  /** The multibody's index in the environment. */
  index: number;
  /** Where it stands when the path does not move it. */
  rest: Transform;
  frame: number;
  playing: boolean;
  mode: GizmoMode | "off";
  liveCollision: boolean;
}) {
  const document = scene.document;
  const described = document.multibodies[index]!;
  const obstacle = described.obstacle!;
  const dofs = described.dofs;
  const file = scene.files.path!;
  const [track, setTrack] = useState<number[][] | null>(null);
  const [atFrame, setAtFrame] = useState<AtFrame | null>(null);
  const [pairs, setPairs] = useState<[string, string][] | null>(null);
  const [failed, setFailed] = useState<string | null>(null);

  // The scene is new after every edit: its motion and what stands at this frame read again.
  useEffect(() => {
    setTrack(null); // until read: a key now would build on the motion before the edit
    const abort = new AbortController();
    getObstaclePath(scene.workspace, scene.files, obstacle, abort.signal).then(
      (found) => !abort.signal.aborted && setTrack(found.configs),
      (e: unknown) => !abort.signal.aborted && setFailed(errorText(e)),
    );
    return () => abort.abort();
  }, [scene, obstacle]);
  useEffect(() => {
    if (playing || !liveCollision) return;
    const abort = new AbortController();
    getPathFrame(scene.workspace, scene.files, frame, abort.signal).then(
      (found) => {
        if (abort.signal.aborted) return;
        setAtFrame({
          robots: { ...standingConfigs(document), ...asRows(found.configs) },
          obstacles: asRows(found.obstacles),
        });
      },
      (e: unknown) => !abort.signal.aborted && setFailed(errorText(e)),
    );
    return () => abort.abort();
  }, [scene, document, frame, playing, liveCollision]);

  const throttle = useMemo(
    () =>
      new LatestThrottle<number[], [string, string][]>(
        async (config) => {
          if (atFrame === null || Object.keys(atFrame.robots).length === 0) return [];
          const obstacles = { ...atFrame.obstacles, [String(obstacle)]: [config] };
          const checked = await checkCollision(
            scene.workspace,
            scene.files.env,
            atFrame.robots,
            {},
            obstacles,
          );
          return checked.collisions?.[0] ?? [];
        },
        (found) => {
          setFailed(null);
          setPairs(found);
          const names = found.flat().filter((n) => n !== "boundary");
          viewer.setEditColliding(bodiesNamed(document, names));
        },
        (e) => setFailed(errorText(e)),
      ),
    [viewer, scene, document, atFrame, obstacle],
  );
  useEffect(
    () => () => {
      throttle.cancel();
      viewer.setEditColliding(null);
      setPairs(null);
    },
    [throttle, viewer],
  );

  const restConfig = baseConfiguration(dofs, rest);
  const pose = track === null ? null : [...(poseAt(track, frame) ?? restConfig)];
  const key = (config: number[]) => {
    if (track === null) return;
    const label = `move ${described.label ?? `obstacle ${obstacle}`} at frame ${frame + 1}`;
    void editing.run(
      putMotion(file, obstacle, keyedMotion(track, frame, config, restConfig), label),
    );
  };
  const keyRef = useRef(key);
  keyRef.current = key;

  const bodies = described.bodies;
  const live = !playing && mode !== "off" && pose !== null;
  useEffect(() => {
    if (!live || pose === null) {
      viewer.detachGizmo();
      return;
    }
    viewer.attachGizmo(bodies, mode, {
      axes: gizmoAxes(dofs),
      change: (delta) => {
        if (liveCollision) throttle.ask(movedBase(dofs, pose, delta));
      },
      commit: (delta) => {
        throttle.cancel();
        keyRef.current(movedBase(dofs, pose, delta));
      },
    });
    return () => viewer.detachGizmo();
  }, [viewer, live, mode, bodies.join(","), dofs, pose?.join(","), liveCollision, throttle]);

  if (track === null || pose === null)
    return failed ? (
      <Text size="xs" c="red">
        {failed}
      </Text>
    ) : (
      <Text size="xs">Reading its path…</Text>
    );
  const keys = motionKeys(track);
  return (
    <Stack gap="xs" data-testid="obstacle-motion">
      <Text size="xs" fw={600}>
        Its own path, at frame {frame + 1}
      </Text>
      <Text size="xs" c="dimmed" data-testid="obstacle-motion-summary">
        {track.length > 0
          ? `${track.length} frames, keys at frames ${keys.map((k) => k + 1).join(", ")}`
          : "None yet: it stands at rest. Move it at a frame to start one from there."}
      </Text>
      {playing ? (
        <Text size="xs">Pause the path to move it at a frame.</Text>
      ) : (
        <DofFields
          dofs={dofs}
          values={pose}
          onChange={(next, final) => {
            if (final) key(next);
            else if (liveCollision) throttle.ask(next);
          }}
        />
      )}
      {liveCollision && pairs !== null && (
        <CollisionBadges pairs={pairs} testId="motion-collision" />
      )}
      <Group gap="xs">
        <Act
          disabled={playing || !keys.includes(frame) || frame === 0}
          onClick={() =>
            void editing.run(
              putMotion(
                file,
                obstacle,
                unkeyedMotion(track, frame),
                `remove its key at ${frame + 1}`,
              ),
            )
          }
        >
          Remove the key here
        </Act>
        <Act
          danger
          disabled={track.length === 0}
          onClick={() => void editing.run(putMotion(file, obstacle, [], "clear its path"))}
        >
          Clear its path
        </Act>
      </Group>
      {failed && (
        <Text size="xs" c="red">
          {failed}
        </Text>
      )}
    </Stack>
  );
}
