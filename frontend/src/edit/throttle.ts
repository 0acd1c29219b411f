/**
 * Checks asked for while dragging, at most `perSecond` a second and one at a time: the newest
 * request waiting replaces older ones, and an answer to a request older than the last answered
 * one is dropped. A drag of a second sends ~30 checks, not one per pointer move.
 */
export class LatestThrottle<Q, A> {
  private waiting: Q | null = null;
  private busy = false;
  private lastStart = -Infinity;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private generation = 0;

  constructor(
    private readonly run: (request: Q) => Promise<A>,
    private readonly answer: (result: A, request: Q) => void,
    private readonly failed: (error: unknown) => void,
    private readonly perSecond = 30,
    private readonly now: () => number = () => performance.now(),
  ) {}

  ask(request: Q): void {
    this.waiting = request;
    this.pump();
  }

  /** Drops what is waiting, and the answer of what is running. */
  cancel(): void {
    this.waiting = null;
    this.generation++;
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
  }

  private pump(): void {
    if (this.busy || this.waiting === null || this.timer !== null) return;
    const wait = this.lastStart + 1000 / this.perSecond - this.now();
    if (wait > 0) {
      this.timer = setTimeout(() => {
        this.timer = null;
        this.pump();
      }, wait);
      return;
    }
    const request = this.waiting;
    const generation = this.generation;
    this.waiting = null;
    this.busy = true;
    this.lastStart = this.now();
    this.run(request)
      .then(
        (result) => generation === this.generation && this.answer(result, request),
        (error: unknown) => generation === this.generation && this.failed(error),
      )
      .finally(() => {
        this.busy = false;
        this.pump();
      });
  }
}
