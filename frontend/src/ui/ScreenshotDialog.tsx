/** A PNG of the view, or of a region dragged on it, at a chosen resolution. */
import { errorText } from "../api/http";
import { Alert, Button, Group, Modal, NumberInput, Stack, Text } from "@mantine/core";
import { useState } from "react";
import { downloadBlob, type Region } from "../scene/capture";
import type { Viewer } from "../scene/viewer";

interface Props {
  opened: boolean;
  onClose: () => void;
  viewer: Viewer | null;
}

/** Lets the user drag a rectangle over the view; resolves with it (CSS pixels of the view). */
export function dragRegion(container: HTMLElement): Promise<Region | null> {
  return new Promise((resolve) => {
    const overlay = document.createElement("div");
    overlay.style.cssText = "position:absolute;inset:0;cursor:crosshair;z-index:10";
    overlay.dataset["testid"] = "region-overlay";
    const box = document.createElement("div");
    box.className = "vizmo-region";
    overlay.appendChild(box);
    container.appendChild(overlay);
    let start: { x: number; y: number } | null = null;
    const local = (e: PointerEvent) => {
      const rect = overlay.getBoundingClientRect();
      return { x: e.clientX - rect.left, y: e.clientY - rect.top };
    };
    const done = (region: Region | null) => {
      overlay.remove();
      window.removeEventListener("keydown", escape);
      resolve(region);
    };
    const escape = (e: KeyboardEvent) => e.key === "Escape" && done(null);
    window.addEventListener("keydown", escape);
    overlay.addEventListener("pointerdown", (e) => {
      start = local(e);
      overlay.setPointerCapture(e.pointerId);
    });
    overlay.addEventListener("pointermove", (e) => {
      if (start === null) return;
      const p = local(e);
      Object.assign(box.style, {
        left: `${Math.min(start.x, p.x)}px`,
        top: `${Math.min(start.y, p.y)}px`,
        width: `${Math.abs(p.x - start.x)}px`,
        height: `${Math.abs(p.y - start.y)}px`,
      });
    });
    overlay.addEventListener("pointerup", (e) => {
      if (start === null) return done(null);
      const p = local(e);
      const region = {
        x: Math.min(start.x, p.x),
        y: Math.min(start.y, p.y),
        width: Math.abs(p.x - start.x),
        height: Math.abs(p.y - start.y),
      };
      done(region.width >= 4 && region.height >= 4 ? region : null);
    });
  });
}

export function ScreenshotDialog({ opened, onClose, viewer }: Props) {
  const [width, setWidth] = useState(1920);
  const [height, setHeight] = useState(1080);
  const [busy, setBusy] = useState(false);
  const [error, setError] = useState<string | null>(null);

  const save = async (region?: Region) => {
    if (viewer === null) return;
    setBusy(true);
    setError(null);
    try {
      // A region keeps its own aspect: the chosen width, and the height that goes with it.
      const h = region ? Math.max(1, Math.round((width * region.height) / region.width)) : height;
      downloadBlob(await viewer.screenshot(width, h, region), "vizmo-snapshot.png");
    } catch (e) {
      setError(errorText(e));
    } finally {
      setBusy(false);
    }
  };

  const drag = async () => {
    if (viewer === null) return;
    onClose();
    const region = await dragRegion(viewer.container);
    if (region !== null) await save(region);
  };

  return (
    <Modal opened={opened} onClose={onClose} title="Snapshot">
      <Stack gap="xs">
        <Group grow>
          <NumberInput
            label="Width"
            min={16}
            max={16384}
            value={width}
            onChange={(v) => typeof v === "number" && setWidth(v)}
          />
          <NumberInput
            label="Height"
            min={16}
            max={16384}
            value={height}
            onChange={(v) => typeof v === "number" && setHeight(v)}
          />
        </Group>
        <Text size="xs" c="dimmed">
          The view is drawn again at this size (not scaled up from the screen).
        </Text>
        {error && <Alert color="red">{error}</Alert>}
        <Group justify="flex-end">
          <Button variant="default" onClick={drag}>
            Drag a region…
          </Button>
          <Button loading={busy} onClick={() => void save()}>
            Save PNG
          </Button>
        </Group>
      </Stack>
    </Modal>
  );
}
