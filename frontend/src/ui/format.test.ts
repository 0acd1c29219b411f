import { describe, expect, it } from "vitest";
import { formatConfiguration, formatNumber, row } from "./format";

describe("format", () => {
  it("prints numbers fixed, tiny and huge ones exponential", () => {
    expect(formatNumber(1.23456)).toBe("1.235");
    expect(formatNumber(0)).toBe("0.000");
    expect(formatNumber(2e-5)).toBe("2.000e-5");
    expect(formatNumber(123456)).toBe("1.235e+5");
  });

  it("names configuration entries", () => {
    expect(formatConfiguration([1, 2], ["x", "y"])).toBe("x=1.000 y=2.000");
    expect(formatConfiguration([1])).toBe("1.000");
  });

  it("slices rows of a flat array", () => {
    expect(Array.from(row(Float32Array.of(1, 2, 3, 4, 5, 6), 3, 1))).toEqual([4, 5, 6]);
  });
});
