import { describe, expect, it } from "vitest";
import { waypointLabel, waypointRole } from "./queries";

describe("query labels", () => {
  it("names start, waypoints and goal", () => {
    expect([0, 1, 2, 3].map((i) => waypointRole(i, 4))).toEqual([
      "start",
      "waypoint",
      "waypoint",
      "goal",
    ]);
    expect([0, 1, 2].map((i) => waypointLabel(0, i, 3, 1))).toEqual(["S", "W1", "G"]);
  });

  it("numbers the queries when there are several", () => {
    expect(waypointLabel(1, 0, 2, 2)).toBe("Q2:S");
  });
});
