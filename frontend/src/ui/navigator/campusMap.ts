/** The campus drawn flat (the navigator page's SVG map): its frame, ways and places in SVG
 * coordinates (y down), the place nearest a click, and colors by mode. */
import type { Campus, Mode, Place } from "../../api/navigator";

type Way = Campus["ways"][number];

export type Point = [number, number];

export interface Frame {
  x0: number;
  y0: number;
  x1: number;
  y1: number;
}

export const MODE_COLORS: Record<Mode, string> = {
  walk: "#2f9e44",
  wheelchair: "#0c8599",
  bike: "#f08c00",
  car: "#e03131",
  bus: "#1971c2",
};

/** The box round every junction, bend and footprint, with a margin. */
export function campusFrame(campus: Campus, margin = 20): Frame {
  const xs: number[] = [];
  const ys: number[] = [];
  const add = ([x, y]: readonly [number, number]) => {
    xs.push(x);
    ys.push(y);
  };
  campus.junctions.forEach((j) => add([j.x, j.y]));
  campus.ways.forEach((w) => (w.points ?? []).forEach(add));
  campus.places.forEach((p) => (p.footprint ?? []).forEach(add));
  if (xs.length === 0) return { x0: 0, y0: 0, x1: 1, y1: 1 };
  return {
    x0: Math.min(...xs) - margin,
    y0: Math.min(...ys) - margin,
    x1: Math.max(...xs) + margin,
    y1: Math.max(...ys) + margin,
  };
}

/** A campus point (y north) in the frame's SVG coordinates (y down). */
export function toSvg([x, y]: readonly [number, number], frame: Frame): Point {
  return [x - frame.x0, frame.y1 - y];
}

/** The SVG point back on the campus. */
export function fromSvg([sx, sy]: readonly [number, number], frame: Frame): Point {
  return [sx + frame.x0, frame.y1 - sy];
}

export function pathData(points: readonly (readonly [number, number])[], frame: Frame): string {
  return points
    .map((p, i) => {
      const [x, y] = toSvg(p, frame);
      return `${i === 0 ? "M" : "L"}${x.toFixed(1)} ${y.toFixed(1)}`;
    })
    .join(" ");
}

function inside([x, y]: Point, polygon: readonly (readonly [number, number])[]): boolean {
  let hit = false;
  for (let i = 0, j = polygon.length - 1; i < polygon.length; j = i++) {
    const [xi, yi] = polygon[i]!;
    const [xj, yj] = polygon[j]!;
    if (yi > y !== yj > y && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) hit = !hit;
  }
  return hit;
}

type Junction = Campus["junctions"][number];

export function junctionsById(campus: Campus): Map<number, Junction> {
  return new Map(campus.junctions.map((j) => [j.id, j]));
}

/** A way's polyline from its source to its target, bends included. */
export function wayPolyline(junctions: ReadonlyMap<number, Junction>, way: Way): Point[] {
  const at = (id: number): Point => {
    const j = junctions.get(id)!;
    return [j.x, j.y];
  };
  return [at(way.source), ...(way.points ?? []).map(([x, y]): Point => [x, y]), at(way.target)];
}

/** The place a click at `point` means: one whose outline holds it, else the one whose
 * entrance is nearest. */
export function placeAt(campus: Campus, point: Point): Place | null {
  const within = campus.places.find(
    (p) => (p.footprint?.length ?? 0) > 2 && inside(point, p.footprint!),
  );
  if (within !== undefined) return within;
  const junctions = junctionsById(campus);
  let best: Place | null = null;
  let distance = Infinity;
  for (const place of campus.places) {
    const j = junctions.get(place.junction);
    if (j === undefined) continue;
    const d = Math.hypot(j.x - point[0], j.y - point[1]);
    if (d < distance) [best, distance] = [place, d];
  }
  return best;
}
