import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { LatestThrottle } from "./throttle";

describe("LatestThrottle", () => {
  beforeEach(() => vi.useFakeTimers());
  afterEach(() => vi.useRealTimers());

  const setup = () => {
    const runs: number[] = [];
    const answers: number[] = [];
    let release: (() => void)[] = [];
    const throttle = new LatestThrottle<number, number>(
      (q) => {
        runs.push(q);
        return new Promise((resolve) => release.push(() => resolve(q * 10)));
      },
      (a) => answers.push(a),
      () => undefined,
      30,
      () => Date.now(),
    );
    const finish = async () => {
      const now = release;
      release = [];
      now.forEach((r) => r());
      await vi.runAllTimersAsync();
    };
    return { throttle, runs, answers, finish };
  };

  it("runs one at a time, the newest waiting request next", async () => {
    const { throttle, runs, answers, finish } = setup();
    throttle.ask(1);
    throttle.ask(2);
    throttle.ask(3);
    expect(runs).toEqual([1]);
    await finish();
    expect(runs).toEqual([1, 3]);
    await finish();
    expect(answers).toEqual([10, 30]);
  });

  it("keeps to the rate", async () => {
    const { throttle, runs, finish } = setup();
    throttle.ask(1);
    await finish();
    throttle.ask(2);
    expect(runs).toEqual([1]);
    await vi.advanceTimersByTimeAsync(40);
    expect(runs).toEqual([1, 2]);
  });

  it("drops the answer of a cancelled request", async () => {
    const { throttle, answers, finish } = setup();
    throttle.ask(1);
    throttle.cancel();
    await finish();
    expect(answers).toEqual([]);
  });
});
