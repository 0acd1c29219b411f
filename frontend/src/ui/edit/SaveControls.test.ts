import { describe, expect, it } from "vitest";
import { copyName } from "./SaveControls";

describe("copyName", () => {
  it("picks a free name next to the file", () => {
    expect(copyName("maps/a.map", [])).toBe("maps/a-edited.map");
    expect(copyName("maps/a.map", ["maps/a-edited.map"])).toBe("maps/a-edited-2.map");
    expect(copyName("v1.0/noext", [])).toBe("v1.0/noext-edited");
  });
});
