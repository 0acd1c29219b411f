import { describe, expect, it } from "vitest";
import type { Campus } from "../../api/navigator";
import { campusFrame, fromSvg, pathData, placeAt, toSvg } from "./campusMap";

const campus = {
  name: "c",
  junctions: [
    { id: 0, x: 0, y: 0, transfers: [], name: null },
    { id: 1, x: 100, y: 50, transfers: [], name: null },
  ],
  ways: [{ id: 0, source: 0, target: 1, points: [[50, 80]], modes: ["walk"] }],
  places: [
    {
      id: "hall",
      name: "Hall",
      kind: "building",
      junction: 0,
      footprint: [
        [10, 10],
        [40, 10],
        [40, 40],
        [10, 40],
      ],
    },
    { id: "stop", name: "Stop", kind: "bus_stop", junction: 1 },
  ],
} as unknown as Campus;

describe("the campus map", () => {
  it("frames everything with a margin, y flipped for SVG", () => {
    const frame = campusFrame(campus, 10);
    expect(frame).toEqual({ x0: -10, y0: -10, x1: 110, y1: 90 });
    expect(toSvg([0, 0], frame)).toEqual([10, 90]);
    expect(fromSvg(toSvg([42, 17], frame), frame)).toEqual([42, 17]);
    expect(
      pathData(
        [
          [0, 0],
          [100, 50],
        ],
        frame,
      ),
    ).toBe("M10.0 90.0 L110.0 40.0");
  });

  it("takes a click inside an outline for its place, else the nearest entrance", () => {
    expect(placeAt(campus, [20, 30])?.id).toBe("hall");
    expect(placeAt(campus, [90, 60])?.id).toBe("stop");
    expect(placeAt(campus, [-5, -5])?.id).toBe("hall");
  });
});
