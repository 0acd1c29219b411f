import { describe, expect, it } from "vitest";
import { containerCodecs, evenSize, frameTimes, movieFileName, movieSize } from "./movie";

describe("frameTimes", () => {
  it("stamps frame i at i/fps for 1/fps", () => {
    expect(frameTimes(3, 4)).toEqual([
      { timestamp: 0, duration: 0.25 },
      { timestamp: 0.25, duration: 0.25 },
      { timestamp: 0.5, duration: 0.25 },
    ]);
  });

  it("rejects frame counts and rates that are not positive", () => {
    expect(() => frameTimes(0, 30)).toThrow(RangeError);
    expect(() => frameTimes(2.5, 30)).toThrow(RangeError);
    expect(() => frameTimes(10, 0)).toThrow(RangeError);
    expect(() => frameTimes(10, Infinity)).toThrow(RangeError);
  });
});

describe("evenSize", () => {
  it("rounds to the nearest even number of at least 2", () => {
    expect(evenSize(800)).toBe(800);
    expect(evenSize(801)).toBe(802);
    expect(evenSize(799.2)).toBe(800);
    expect(evenSize(1)).toBe(2);
    expect(movieSize(1279, 721)).toEqual({ width: 1280, height: 722 });
  });

  it("rejects sizes that are not positive", () => {
    expect(() => evenSize(0)).toThrow(RangeError);
    expect(() => evenSize(Number.NaN)).toThrow(RangeError);
  });
});

describe("movieFileName", () => {
  it("adds the extension", () => {
    expect(movieFileName("orbit", "mp4")).toBe("orbit.mp4");
    expect(movieFileName("orbit", "webm")).toBe("orbit.webm");
  });

  it("replaces characters file systems reject and names an empty base", () => {
    expect(movieFileName('a/b: "c"?', "mp4")).toBe("a_b_ _c_.mp4");
    expect(movieFileName("  ", "webm")).toBe("movie.webm");
  });
});

describe("containerCodecs", () => {
  it("prefers H.264 in MP4 and falls back to the VP and AV1 codecs", () => {
    expect(containerCodecs("mp4")).toEqual(["avc", "vp9", "av1", "vp8"]);
  });

  it("has no H.264 in WebM", () => {
    expect(containerCodecs("webm")).toEqual(["vp9", "av1", "vp8"]);
  });
});
