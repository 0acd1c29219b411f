/** The runs of colliding frames of a path, as spans of the timeline (fractions of its width). */

export interface Span {
  first: number;
  last: number;
}

export function collidingRuns(valid: readonly boolean[]): Span[] {
  const out: Span[] = [];
  let start = -1;
  valid.forEach((ok, i) => {
    if (!ok && start < 0) start = i;
    if (ok && start >= 0) {
      out.push({ first: start, last: i - 1 });
      start = -1;
    }
  });
  if (start >= 0) out.push({ first: start, last: valid.length - 1 });
  return out;
}

/** Left and width in percent of a timeline of `frames` frames, frame i centred at i/(frames-1). */
export function spanPercent(span: Span, frames: number): { left: number; width: number } {
  if (frames <= 1) return { left: 0, width: 100 };
  const step = 100 / (frames - 1);
  const left = Math.max(span.first * step - step / 2, 0);
  const right = Math.min(span.last * step + step / 2, 100);
  return { left, width: Math.max(right - left, 0.4) };
}
