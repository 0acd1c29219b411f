import { describe, expect, it } from "vitest";
import {
  BACKGROUND_COLOR,
  COLLISION_COLOR,
  INVALID_COLOR,
  PATH_COLOR,
  SELECTION_COLOR,
  colorDistance,
  componentPalette,
  gradient,
  hexToRgb,
  nodeColors,
  rgbToHex,
  srgbToLinear,
  type RGB,
} from "./colors";

const none = new Map<number, RGB>();

function entry(palette: Float32Array, c: number): RGB {
  return [palette[3 * c]!, palette[3 * c + 1]!, palette[3 * c + 2]!];
}

function saturation([r, g, b]: RGB): number {
  const max = Math.max(r, g, b);
  const min = Math.min(r, g, b);
  const l = (max + min) / 2;
  return max === min ? 0 : (max - min) / (1 - Math.abs(2 * l - 1));
}

describe("componentPalette", () => {
  it("is deterministic for a seed and differs between seeds", () => {
    const a = componentPalette(50, { mode: "random", seed: 7 }, none);
    expect(componentPalette(50, { mode: "random", seed: 7 }, none)).toEqual(a);
    expect(componentPalette(50, { mode: "random", seed: 8 }, none)).not.toEqual(a);
  });

  it("keeps a component's color when the component count changes", () => {
    const few = componentPalette(5, { mode: "random", seed: 3 }, none);
    const many = componentPalette(500, { mode: "random", seed: 3 }, none);
    expect(many.subarray(0, 15)).toEqual(few);
  });

  it("separates the first 12 colors well for every seed", () => {
    for (let seed = 0; seed < 50; seed++) {
      const palette = componentPalette(12, { mode: "random", seed }, none);
      let min = Infinity;
      for (let a = 0; a < 12; a++) {
        for (let b = a + 1; b < 12; b++) {
          min = Math.min(min, colorDistance(entry(palette, a), entry(palette, b)));
        }
      }
      expect(min, `seed ${seed}`).toBeGreaterThan(0.15);
    }
  });

  it("stays away from black, white, the background and the role colors", () => {
    const avoided = [[0, 0, 0], [1, 1, 1], BACKGROUND_COLOR, PATH_COLOR, INVALID_COLOR];
    const roles = [...avoided, COLLISION_COLOR, SELECTION_COLOR] as RGB[];
    for (const seed of [0, 1, 42]) {
      const palette = componentPalette(300, { mode: "random", seed }, none);
      for (let c = 0; c < 300; c++) {
        for (const role of roles) {
          expect(colorDistance(entry(palette, c), role)).toBeGreaterThan(0.2);
        }
      }
    }
  });

  it("gives component 0 a vivid color", () => {
    for (let seed = 0; seed < 20; seed++) {
      const first = entry(componentPalette(1, { mode: "random", seed }, none), 0);
      expect(saturation(first)).toBeGreaterThan(0.8);
      const l = (Math.max(...first) + Math.min(...first)) / 2;
      expect(l).toBeGreaterThan(0.4);
      expect(l).toBeLessThan(0.65);
    }
  });

  it("paints every component alike in single mode", () => {
    const palette = componentPalette(4, { mode: "single", color: [0.2, 0.4, 0.6] }, none);
    for (let c = 0; c < 4; c++) expect(entry(palette, c)).toEqual([0.2, 0.4, 0.6].map(Math.fround));
  });

  it("applies overrides on top of either mode and ignores those out of range", () => {
    const overrides = new Map<number, RGB>([
      [1, [1, 0, 0]],
      [9, [0, 1, 0]],
    ]);
    const single = componentPalette(3, { mode: "single", color: [0, 0, 1] }, overrides);
    expect(Array.from(single)).toEqual([0, 0, 1, 1, 0, 0, 0, 0, 1]);
    const random = componentPalette(3, { mode: "random", seed: 1 }, overrides);
    const plain = componentPalette(3, { mode: "random", seed: 1 }, none);
    expect(entry(random, 1)).toEqual([1, 0, 0]);
    expect(entry(random, 0)).toEqual(entry(plain, 0));
    expect(entry(random, 2)).toEqual(entry(plain, 2));
  });
});

describe("nodeColors", () => {
  const palette = new Float32Array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);

  it("copies each node's component color", () => {
    const colors = nodeColors(new Uint32Array([1, 0, 1]), palette);
    expect(Array.from(colors)).toEqual(
      [0.4, 0.5, 0.6, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6].map(Math.fround),
    );
  });

  it("writes into out and greys components past the palette", () => {
    const out = new Float32Array(6);
    expect(nodeColors(new Uint32Array([0, 5]), palette, out)).toBe(out);
    expect(Array.from(out)).toEqual([0.1, 0.2, 0.3, 0.5, 0.5, 0.5].map(Math.fround));
    expect(() => nodeColors(new Uint32Array(3), palette, out)).toThrow(RangeError);
  });
});

describe("hex", () => {
  it("round-trips", () => {
    for (const hex of ["#000000", "#ffffff", "#1b1d23", "#00e5ff", "#ff1a8c"]) {
      expect(rgbToHex(hexToRgb(hex))).toBe(hex);
    }
    expect(rgbToHex(hexToRgb("#F0a"))).toBe("#ff00aa");
    expect(hexToRgb("ff0000")).toEqual([1, 0, 0]);
  });

  it("clamps and rounds when writing, rejects malformed input", () => {
    expect(rgbToHex([1.5, -0.2, 0.5])).toBe("#ff0080");
    expect(() => hexToRgb("#12345")).toThrow();
    expect(() => hexToRgb("red")).toThrow();
  });
});

describe("gradient", () => {
  it("interpolates and clamps t", () => {
    expect(gradient(0.25, [0, 0, 0], [1, 0.5, 0])).toEqual([0.25, 0.125, 0]);
    expect(gradient(-1, [0.2, 0.2, 0.2], [1, 1, 1])).toEqual([0.2, 0.2, 0.2]);
    expect(gradient(2, [0.2, 0.2, 0.2], [1, 1, 1])).toEqual([1, 1, 1]);
  });
});

it("converts sRGB to linear", () => {
  const linear = srgbToLinear(new Float32Array([0, 0.5, 1]));
  expect(linear[0]).toBe(0);
  expect(linear[1]).toBeCloseTo(0.214, 3);
  expect(linear[2]).toBeCloseTo(1, 6);
});
