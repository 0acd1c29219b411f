/** The campus as a flat SVG map: buildings, parking and ways (roads wide, paths thin, stairs
 * dotted), the start and goal, and the routes found (the chosen one on top, by mode colors).
 * A click names the place under it (or nearest). */
import type { MouseEvent } from "react";
import type { Campus, Place, RouteOut } from "../../api/navigator";
import {
  MODE_COLORS,
  campusFrame,
  fromSvg,
  junctionsById,
  pathData,
  placeAt,
  toSvg,
  wayPolyline,
} from "./campusMap";

const PLACE_FILL: Record<string, string> = {
  building: "#ced4da",
  parking: "#e9ecef",
  bus_stop: "#a5d8ff",
  landmark: "#d3f9d8",
};

export function CampusMap({
  campus,
  routes,
  chosen,
  start,
  goal,
  onPick,
}: {
  campus: Campus;
  routes: readonly RouteOut[];
  chosen: number;
  start: Place | null;
  goal: Place | null;
  onPick: (place: Place) => void;
}) {
  const frame = campusFrame(campus);
  const junctions = junctionsById(campus);
  const click = (event: MouseEvent<SVGSVGElement>) => {
    // The screen point in the viewBox's units, whatever the scaling and letterboxing.
    const screen = event.currentTarget.getScreenCTM();
    if (screen === null) return;
    const point = new DOMPoint(event.clientX, event.clientY).matrixTransform(screen.inverse());
    const place = placeAt(campus, fromSvg([point.x, point.y], frame));
    if (place !== null) onPick(place);
  };
  const marker = (place: Place | null, label: string, color: string) => {
    const j = place === null ? undefined : junctions.get(place.junction);
    if (j === undefined) return null;
    const [x, y] = toSvg([j.x, j.y], frame);
    return (
      <g data-testid={`marker-${label}`}>
        <circle cx={x} cy={y} r={7} fill={color} stroke="white" strokeWidth={2} />
        <text x={x} y={y + 3.5} fontSize={9} textAnchor="middle" fill="white" fontWeight={700}>
          {label}
        </text>
      </g>
    );
  };
  const order = routes.map((_, k) => k).filter((k) => k !== chosen);
  if (chosen < routes.length) order.push(chosen);
  return (
    <svg
      data-testid="campus-map"
      data-x0={frame.x0}
      data-y1={frame.y1}
      viewBox={`0 0 ${frame.x1 - frame.x0} ${frame.y1 - frame.y0}`}
      style={{ width: "100%", height: "100%", background: "#f8f9fa", cursor: "crosshair" }}
      onClick={click}
    >
      {campus.places.map((p) =>
        (p.footprint?.length ?? 0) > 2 ? (
          <path
            key={p.id}
            d={`${pathData(p.footprint!, frame)} Z`}
            fill={PLACE_FILL[p.kind] ?? "#dee2e6"}
            stroke="#868e96"
          />
        ) : null,
      )}
      {campus.ways.map((w) => {
        const road = w.modes.includes("car");
        return (
          <path
            key={w.id}
            d={pathData(wayPolyline(junctions, w), frame)}
            fill="none"
            stroke={road ? "#adb5bd" : "#ced4da"}
            strokeWidth={road ? 8 : 3}
            strokeDasharray={w.stairs ? "2 3" : undefined}
            strokeLinecap="round"
          />
        );
      })}
      {order.map((k) => (
        <g
          key={k}
          data-testid={k === chosen ? "chosen-route" : undefined}
          opacity={k === chosen ? 1 : 0.35}
        >
          {routes[k]!.legs.map((leg, i) => (
            <path
              key={i}
              d={pathData(leg.points, frame)}
              fill="none"
              stroke={MODE_COLORS[leg.mode]}
              strokeWidth={k === chosen ? 5 : 3}
              strokeLinejoin="round"
              strokeLinecap="round"
            />
          ))}
        </g>
      ))}
      {campus.places
        .filter(
          (p) => (p.kind === "building" || p.kind === "parking") && (p.footprint?.length ?? 0) > 2,
        )
        .map((p) => {
          const xs = p.footprint!.map(([x]) => x);
          const ys = p.footprint!.map(([, y]) => y);
          const centre: [number, number] = [
            (Math.min(...xs) + Math.max(...xs)) / 2,
            (Math.min(...ys) + Math.max(...ys)) / 2,
          ];
          const [x, y] = toSvg(centre, frame);
          return (
            <text key={p.id} x={x} y={y} fontSize={10} textAnchor="middle" fill="#343a40">
              {p.name}
            </text>
          );
        })}
      {marker(start, "A", "#2b8a3e")}
      {marker(goal, "B", "#c92a2a")}
    </svg>
  );
}
