/** A movie of the path animation: every frame (or every k-th) rendered offscreen in turn and
 * encoded in the browser (WebCodecs), as MP4 or WebM. */
import { errorText } from "../api/http";
import {
  Alert,
  Button,
  Group,
  Modal,
  NumberInput,
  Progress,
  Select,
  Stack,
  Text,
} from "@mantine/core";
import { useEffect, useRef, useState } from "react";
import { downloadBlob } from "../scene/capture";
import { encodableCodecs, movieFileName, movieSize, type MovieFormat } from "../scene/movie";
import { recordViewerMovie } from "../scene/viewerMovie";
import type { Viewer } from "../scene/viewer";

interface Props {
  opened: boolean;
  onClose: () => void;
  viewer: Viewer | null;
  frames: number;
  name: string;
  onRecorded: (movie: { frames: number; bytes: number; type: string }) => void;
}

export function MovieDialog({ opened, onClose, viewer, frames, name, onRecorded }: Props) {
  const [format, setFormat] = useState<MovieFormat>("mp4");
  const [width, setWidth] = useState(1280);
  const [height, setHeight] = useState(720);
  const [fps, setFps] = useState(30);
  const [every, setEvery] = useState(1);
  const [progress, setProgress] = useState<number | null>(null);
  const [codecs, setCodecs] = useState<string[]>([]);
  const [error, setError] = useState<string | null>(null);
  const abort = useRef<AbortController | null>(null);
  const count = Math.ceil(frames / Math.max(every, 1));

  useEffect(() => {
    if (!opened) return;
    const size = movieSize(width, height);
    let live = true;
    encodableCodecs(format, size.width, size.height).then(
      (found) => live && setCodecs(found),
      () => live && setCodecs([]),
    );
    return () => {
      live = false;
    };
  }, [opened, format, width, height]);

  const record = async () => {
    if (viewer === null) return;
    const controller = new AbortController();
    abort.current = controller;
    setError(null);
    setProgress(0);
    try {
      const blob = await recordViewerMovie(viewer, {
        format,
        width,
        height,
        fps,
        frames: Array.from({ length: count }, (_, i) => i * every),
        signal: controller.signal,
        onProgress: (done, total) => setProgress(done / total),
      });
      onRecorded({ frames: count, bytes: blob.size, type: blob.type });
      downloadBlob(blob, movieFileName(name.replace(/\.[^.]*$/, ""), format));
    } catch (e) {
      if (!controller.signal.aborted) setError(errorText(e));
    } finally {
      abort.current = null;
      setProgress(null);
    }
  };

  return (
    <Modal
      opened={opened}
      onClose={() => (abort.current ? abort.current.abort() : onClose())}
      title="Movie of the path"
    >
      <Stack gap="xs">
        <Select
          label="Format"
          data={["mp4", "webm"]}
          value={format}
          onChange={(v) => v && setFormat(v as MovieFormat)}
          allowDeselect={false}
        />
        <Group grow>
          <NumberInput
            label="Width"
            min={16}
            max={3840}
            value={width}
            onChange={(v) => typeof v === "number" && setWidth(v)}
          />
          <NumberInput
            label="Height"
            min={16}
            max={2160}
            value={height}
            onChange={(v) => typeof v === "number" && setHeight(v)}
          />
        </Group>
        <Group grow>
          <NumberInput
            label="Frames per second"
            min={1}
            max={120}
            value={fps}
            onChange={(v) => typeof v === "number" && setFps(v)}
          />
          <NumberInput
            label="Every k-th path frame"
            min={1}
            value={every}
            onChange={(v) => typeof v === "number" && setEvery(v)}
          />
        </Group>
        <Text size="xs" c="dimmed">
          {count} frames, {(count / fps).toFixed(1)} s; codec: {codecs[0] ?? "none available"}
        </Text>
        {progress !== null && <Progress value={progress * 100} aria-label="Recording progress" />}
        {error && <Alert color="red">{error}</Alert>}
        <Group justify="flex-end">
          {progress !== null ? (
            <Button variant="default" onClick={() => abort.current?.abort()}>
              Cancel
            </Button>
          ) : (
            <Button onClick={() => void record()} disabled={frames === 0 || codecs.length === 0}>
              Record
            </Button>
          )}
        </Group>
      </Stack>
    </Modal>
  );
}
