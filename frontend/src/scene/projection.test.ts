import { describe, expect, it } from "vitest";
import {
  buildGrid,
  fitViewport,
  formatTick,
  nearestInGrid,
  nearestNode,
  niceTicks,
  panViewport,
  projectNodes,
  projectToScreen,
  projectionBounds,
  screenToData,
  viewBounds,
  zoomViewport,
} from "./projection";

describe("projectNodes", () => {
  const configs = new Float32Array([0, 1, 2, 10, 11, 12]);

  it("picks two DOFs of every configuration", () => {
    expect(Array.from(projectNodes(configs, 3, 2, 0))).toEqual([2, 0, 12, 10]);
    expect(Array.from(projectNodes(configs, 3, 1, 1))).toEqual([1, 1, 11, 11]);
  });

  it("writes into out and rejects axes past the DOFs", () => {
    const out = new Float32Array(4);
    expect(projectNodes(configs, 3, 0, 1, out)).toBe(out);
    expect(Array.from(out)).toEqual([0, 1, 10, 11]);
    expect(() => projectNodes(configs, 3, 0, 3)).toThrow(RangeError);
    expect(() => projectNodes(configs, 3, 0, 1, new Float32Array(3))).toThrow(RangeError);
  });
});

describe("projectionBounds", () => {
  const points = new Float32Array([0, 5, 10, 7]);

  it("uses finite DOF bounds, else the padded data range", () => {
    const bounds = projectionBounds(points, [
      { lower: -3, upper: 3 },
      { lower: null, upper: 9 },
    ]);
    expect(bounds).toEqual({ minX: -3, maxX: 3, minY: 4.9, maxY: 7.1 });
    expect(projectionBounds(points)).toEqual({ minX: -0.5, maxX: 10.5, minY: 4.9, maxY: 7.1 });
  });

  it("never has zero size", () => {
    const single = projectionBounds(new Float32Array([2, 0]));
    expect(single.maxX - single.minX).toBeGreaterThan(0);
    expect(single.maxY - single.minY).toBeGreaterThan(0);
    expect(projectionBounds(new Float32Array(0))).toEqual({ minX: -1, maxX: 1, minY: -1, maxY: 1 });
    const flat = projectionBounds(points, [{ lower: 1, upper: 1 }, undefined]);
    expect(flat.maxX).toBeGreaterThan(flat.minX);
  });

  it("ignores non-finite values", () => {
    const bounds = projectionBounds(new Float32Array([NaN, Infinity, 1, 2, 3, 4]));
    expect(bounds.minX).toBeCloseTo(0.9);
    expect(bounds.maxX).toBeCloseTo(3.1);
    expect(bounds.maxY).toBeCloseTo(4.1);
  });
});

describe("viewport", () => {
  const area = { left: 50, top: 10, width: 200, height: 100 };
  const home = fitViewport({ minX: 0, maxX: 2, minY: -1, maxY: 1 }, area);

  it("maps the bounds onto the area with y up", () => {
    const screen = projectToScreen(new Float32Array([0, -1, 2, 1]), home);
    expect(Array.from(screen)).toEqual([50, 110, 250, 10]);
    expect(screenToData(home, 150, 60)).toEqual([1, 0]);
    expect(viewBounds(home, area)).toEqual({ minX: 0, maxX: 2, minY: -1, maxY: 1 });
  });

  it("zooms about the cursor", () => {
    const before = screenToData(home, 80, 30);
    const zoomed = zoomViewport(home, 4, 80, 30);
    const after = screenToData(zoomed, 80, 30);
    expect(after[0]).toBeCloseTo(before[0], 12);
    expect(after[1]).toBeCloseTo(before[1], 12);
    expect(zoomed.scaleX).toBe(4 * home.scaleX);
  });

  it("pans by pixels", () => {
    const panned = panViewport(home, 10, -5);
    expect(screenToData(panned, 160, 55)).toEqual(screenToData(home, 150, 60));
  });
});

describe("ticks", () => {
  it("takes round steps inside the range", () => {
    expect(niceTicks(0, 1, 5)).toEqual([0, 0.2, 0.4, 0.6, 0.8, 1]);
    expect(niceTicks(-3.2, 3.2, 4)).toEqual([-2, 0, 2]);
    expect(niceTicks(1, 1, 5)).toEqual([1]);
    expect(niceTicks(0, 1e6, 3)).toEqual([0, 500000, 1000000]);
  });

  it("formats with the step's decimals and no negative zero", () => {
    expect(formatTick(0.6000000000000001, 0.2)).toBe("0.6");
    expect(formatTick(-1e-17, 0.05)).toBe("0.00");
    expect(formatTick(1500, 500)).toBe("1500");
  });
});

describe("nearest node", () => {
  const points = new Float32Array([0, 0, 10, 0, 10, 10, 3, 4, 3, 4]);

  it("finds the nearest point within the distance, lowest index on ties", () => {
    expect(nearestNode(points, 9, 1, 5)).toBe(1);
    expect(nearestNode(points, 3, 4.5, 1)).toBe(3);
    expect(nearestNode(points, 50, 50, 5)).toBe(-1);
    expect(nearestNode(points, 3, 9, 5)).toBe(3);
  });

  it("skips points not included", () => {
    const include = new Uint8Array([1, 1, 1, 0, 1]);
    expect(nearestNode(points, 3, 4, 1, include)).toBe(4);
    expect(nearestNode(points, 3, 4, 1, new Uint8Array(5))).toBe(-1);
  });

  it("agrees with the linear scan through a grid", () => {
    let seed = 12345;
    const random = (): number =>
      ((seed = (Math.imul(seed, 1103515245) + 12345) >>> 0) / 2 ** 32) * 100;
    const many = Float32Array.from({ length: 20000 }, random);
    const include = Uint8Array.from({ length: 10000 }, (_, k) => (k % 7 === 0 ? 0 : 1));
    const bounds = { minX: 0, maxX: 100, minY: 0, maxY: 100 };
    const grid = buildGrid(many, bounds, 4, include);
    expect(grid.nodes.length).toBe(include.reduce((a, b) => a + b, 0));
    for (let q = 0; q < 500; q++) {
      const x = random() * 1.2 - 10;
      const y = random() * 1.2 - 10;
      expect(nearestInGrid(grid, many, x, y, 3)).toBe(nearestNode(many, x, y, 3, include));
    }
  });

  it("leaves out points outside the grid's bounds", () => {
    const grid = buildGrid(points, { minX: 0, maxX: 5, minY: 0, maxY: 5 }, 2);
    expect(Array.from(grid.nodes).sort()).toEqual([0, 3, 4]);
    expect(nearestInGrid(grid, points, 9, 1, 5)).toBe(-1);
    expect(nearestInGrid(grid, points, 3, 4, 1)).toBe(3);
  });
});
