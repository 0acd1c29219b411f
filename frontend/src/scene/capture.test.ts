import { describe, expect, it } from "vitest";
import { clampResolution, flipRows, normalizeRegion, viewOffset } from "./capture";

describe("clampResolution", () => {
  it("keeps a resolution that fits", () => {
    expect(clampResolution(1920, 1080, 4096)).toEqual({ width: 1920, height: 1080 });
  });

  it("scales down to the largest texture side, keeping the aspect", () => {
    expect(clampResolution(8192, 4096, 4096)).toEqual({ width: 4096, height: 2048 });
    expect(clampResolution(1000, 20000, 16384)).toEqual({ width: 819, height: 16384 });
  });

  it("rounds to whole pixels of at least one", () => {
    expect(clampResolution(100.4, 0.2, 4096)).toEqual({ width: 100, height: 1 });
  });

  it("rejects sizes that are not positive", () => {
    expect(() => clampResolution(0, 100, 4096)).toThrow(RangeError);
    expect(() => clampResolution(100, Number.NaN, 4096)).toThrow(RangeError);
    expect(() => clampResolution(Infinity, 100, 4096)).toThrow(RangeError);
  });
});

describe("normalizeRegion", () => {
  const view = { width: 800, height: 600 };

  it("makes a rectangle dragged up and left positive", () => {
    expect(normalizeRegion({ x: 300, y: 200, width: -100, height: -50 }, view)).toEqual({
      x: 200,
      y: 150,
      width: 100,
      height: 50,
    });
  });

  it("clips to the view", () => {
    expect(normalizeRegion({ x: -10, y: 500, width: 110, height: 200 }, view)).toEqual({
      x: 0,
      y: 500,
      width: 100,
      height: 100,
    });
  });

  it("is null when nothing is left", () => {
    expect(normalizeRegion({ x: 10, y: 10, width: 0, height: 40 }, view)).toBeNull();
    expect(normalizeRegion({ x: 900, y: 10, width: 50, height: 40 }, view)).toBeNull();
  });
});

describe("viewOffset", () => {
  const view = { width: 800, height: 600 };

  it("is the whole view when the aspect matches", () => {
    expect(viewOffset(view, 800 / 600)).toEqual({
      fullWidth: 800,
      fullHeight: 600,
      x: 0,
      y: 0,
      width: 800,
      height: 600,
    });
  });

  it("keeps the vertical field and widens about the centre for a wider image", () => {
    expect(viewOffset(view, 16 / 9)).toEqual({
      fullWidth: 800,
      fullHeight: 600,
      x: (800 - 600 * (16 / 9)) / 2,
      y: 0,
      width: 600 * (16 / 9),
      height: 600,
    });
  });

  it("narrows for a taller image", () => {
    const offset = viewOffset(view, 1);
    expect(offset).toMatchObject({ x: 100, y: 0, width: 600, height: 600 });
  });

  it("selects a region of the view", () => {
    expect(viewOffset(view, 2, { x: 100, y: 50, width: 200, height: 100 })).toEqual({
      fullWidth: 800,
      fullHeight: 600,
      x: 100,
      y: 50,
      width: 200,
      height: 100,
    });
  });

  it("fits a region to the image aspect by its height", () => {
    expect(viewOffset(view, 1, { x: 300, y: 100, width: -200, height: 100 })).toMatchObject({
      x: 150,
      y: 100,
      width: 100,
      height: 100,
    });
  });

  it("rejects an empty region", () => {
    expect(() => viewOffset(view, 1, { x: 5, y: 5, width: 0, height: 0 })).toThrow(RangeError);
  });
});

describe("flipRows", () => {
  it("reverses the order of rows", () => {
    const rows = Uint8Array.from([
      1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 6, 6, 6, 6,
    ]);
    expect(Array.from(flipRows(rows, 2, 3))).toEqual([
      5, 5, 5, 5, 6, 6, 6, 6, 3, 3, 3, 3, 4, 4, 4, 4, 1, 1, 1, 1, 2, 2, 2, 2,
    ]);
  });

  it("rejects a buffer of the wrong length", () => {
    expect(() => flipRows(new Uint8Array(12), 2, 2)).toThrow(RangeError);
  });
});
