import { describe, expect, it } from "vitest";
import { collidingRuns, spanPercent } from "./collisionMarks";

describe("collision marks", () => {
  it("finds runs of invalid frames", () => {
    expect(collidingRuns([true, false, false, true, false])).toEqual([
      { first: 1, last: 2 },
      { first: 4, last: 4 },
    ]);
    expect(collidingRuns([true, true])).toEqual([]);
  });

  it("places runs on the timeline", () => {
    expect(spanPercent({ first: 0, last: 0 }, 11)).toEqual({ left: 0, width: 5 });
    expect(spanPercent({ first: 10, last: 10 }, 11)).toEqual({ left: 95, width: 5 });
    expect(spanPercent({ first: 0, last: 0 }, 1)).toEqual({ left: 0, width: 100 });
  });
});
