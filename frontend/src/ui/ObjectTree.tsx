/** The object tree: robots and their bodies, obstacles, the roadmap's components, the path and
 * the queries. Selecting an item shows it in the properties panel; the checkboxes show or hide. */
import { Checkbox, ColorSwatch, Group, NavLink, ScrollArea, Text } from "@mantine/core";
import { memo, type ReactNode } from "react";
import type { LoadedScene } from "../api/workspace";
import { rgbToHex } from "../scene/colors";
import type { TreeSelection, ViewOptions } from "./viewState";

/** Components listed by name; the rest are reached from the roadmap's properties. */
export const LISTED_COMPONENTS = 100;

interface Props {
  scene: LoadedScene | null;
  options: ViewOptions;
  onChange: (patch: Partial<ViewOptions>) => void;
  selection: TreeSelection;
  onSelect: (selection: TreeSelection) => void;
  /** (components, 3) sRGB colors of the components as drawn. */
  palette: Float32Array;
}

const same = (a: TreeSelection, b: TreeSelection): boolean =>
  JSON.stringify(a) === JSON.stringify(b);

export function componentShown(options: ViewOptions, component: number): boolean {
  return options.visibleComponents === null || options.visibleComponents[component] === 1;
}

/** The visibility array with one component toggled (all shown again when none is hidden). */
export function toggledComponent(
  options: ViewOptions,
  count: number,
  component: number,
): Uint8Array | null {
  const visible =
    options.visibleComponents === null
      ? new Uint8Array(count).fill(1)
      : options.visibleComponents.slice();
  visible[component] = visible[component] ? 0 : 1;
  return visible.every((v) => v === 1) ? null : visible;
}

export const ObjectTree = memo(function ObjectTree({
  scene,
  options,
  onChange,
  selection,
  onSelect,
  palette,
}: Props) {
  if (scene === null) return <Text c="dimmed">No scene open</Text>;
  const doc = scene.document;
  const item = (
    label: ReactNode,
    target: TreeSelection,
    children?: ReactNode,
    extra?: ReactNode,
  ) => (
    <NavLink
      key={JSON.stringify(target)}
      label={
        <Group gap={4} wrap="nowrap">
          {extra}
          <span>{label}</span>
        </Group>
      }
      active={same(selection, target)}
      onClick={() => onSelect(target)}
      childrenOffset={12}
      defaultOpened={target.kind === "scene"}
      py={2}
    >
      {children}
    </NavLink>
  );
  return (
    <ScrollArea h="100%" data-testid="object-tree">
      {item(
        "Scene",
        { kind: "scene" },
        <>
          {doc.multibodies.map((m, index) =>
            item(
              `${m.robot !== null ? "Robot" : m.moving ? "Moving obstacle" : "Obstacle"} ${m.label ?? index}`,
              { kind: "multibody", index },
              m.bodies.length > 1
                ? m.bodies.map((b) => item(doc.bodies[b]!.name, { kind: "body", index: b }))
                : undefined,
            ),
          )}
          {doc.roadmap &&
            item(
              `Roadmap (${doc.roadmap.nodes} nodes)`,
              { kind: "roadmap" },
              doc.roadmap.component_sizes.slice(0, LISTED_COMPONENTS).map((size, c) =>
                item(
                  `Component ${c} (${size})`,
                  { kind: "component", index: c },
                  undefined,
                  <>
                    <Checkbox
                      size="xs"
                      aria-label={`Show component ${c}`}
                      checked={componentShown(options, c)}
                      onClick={(e) => e.stopPropagation()}
                      onChange={() =>
                        onChange({
                          visibleComponents: toggledComponent(options, doc.roadmap!.components, c),
                        })
                      }
                    />
                    <ColorSwatch size={10} color={rgbToHex(paletteColor(palette, c))} />
                  </>,
                ),
              ),
            )}
          {doc.path && item(`Path (${doc.path.frames} frames)`, { kind: "path" })}
          {doc.queries.map((_, index) => item(`Query ${index + 1}`, { kind: "query", index }))}
        </>,
      )}
    </ScrollArea>
  );
});

export function paletteColor(palette: Float32Array, component: number): [number, number, number] {
  return [
    palette[3 * component] ?? 0.5,
    palette[3 * component + 1] ?? 0.5,
    palette[3 * component + 2] ?? 0.5,
  ];
}
