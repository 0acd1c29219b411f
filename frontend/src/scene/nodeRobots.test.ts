import { describe, expect, it } from "vitest";
import { sampleRows } from "./nodeRobots";

describe("node robots", () => {
  it("samples rows evenly, keeping all when few", () => {
    expect(sampleRows([4, 5, 6], 5)).toEqual([4, 5, 6]);
    expect(
      sampleRows(
        Array.from({ length: 10 }, (_, i) => i),
        5,
      ),
    ).toEqual([0, 2, 4, 6, 8]);
  });
});
