/**
 * A moving obstacle's own path: one configuration per frame, played on the path's clock. The
 * user shapes it by keys: put the obstacle somewhere at a frame and it moves there in a straight
 * line (in configuration space) from the key before, and on to the key after. Keys are not
 * stored: they are the frames where the motion turns (its first and last frame, and every
 * frame where its velocity changes), so any path, a loaded one too, can be keyed further.
 */

type Track = readonly (readonly number[])[];

/** The frames where the motion turns: the first, the last, and where its velocity changes. */
export function motionKeys(track: Track, epsilon = 1e-7): number[] {
  const last = track.length - 1;
  if (last < 0) return [];
  const keys = [0];
  for (let f = 1; f < last; f++) {
    const [before, here, after] = [track[f - 1]!, track[f]!, track[f + 1]!];
    const turns = here.some(
      (v, k) => Math.abs(before[k]! - 2 * v + after[k]!) > epsilon * Math.max(1, Math.abs(v)),
    );
    if (turns) keys.push(f);
  }
  if (last > 0) keys.push(last);
  return keys;
}

/** The dense motion through keys (frame -> configuration): linear between them, from frame
 * 0 to the last key; frames before the first key stand at it. */
function throughKeys(keys: ReadonlyMap<number, readonly number[]>): number[][] {
  const frames = [...keys.keys()].sort((a, b) => a - b);
  const out: number[][] = [];
  frames.forEach((frame, i) => {
    const here = keys.get(frame)!;
    const previous = i > 0 ? frames[i - 1]! : -1;
    const from = i > 0 ? keys.get(previous)! : here;
    for (let f = previous + 1; f <= frame; f++) {
      const t = i > 0 ? (f - previous) / (frame - previous) : 1;
      out.push(here.map((v, k) => from[k]! + (v - from[k]!) * t));
    }
  });
  return out;
}

function keysOf(track: Track): Map<number, readonly number[]> {
  return new Map(motionKeys(track).map((f) => [f, track[f]!]));
}

/**
 * The motion with the obstacle at `pose` on `frame`, the frames around it following the new
 * key. Without a motion yet, it starts at `rest` on frame 0.
 */
export function keyedMotion(
  track: Track,
  frame: number,
  pose: readonly number[],
  rest: readonly number[],
): number[][] {
  const keys = keysOf(track.length > 0 ? track : [rest]);
  keys.set(frame, pose);
  return throughKeys(keys);
}

/** The motion without its key on `frame` (a motion keyed only there is gone: empty). */
export function unkeyedMotion(track: Track, frame: number): number[][] {
  const keys = keysOf(track);
  keys.delete(frame);
  return keys.size === 0 ? [] : throughKeys(keys);
}

/** The configuration of the obstacle at `frame` (a motion that ended holds its last). */
export function poseAt(track: Track, frame: number): readonly number[] | undefined {
  return track[Math.min(frame, track.length - 1)];
}
