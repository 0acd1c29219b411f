/** Path playback as a small state machine: the frame (fractional while playing), direction,
 * speed in frames per second, looping. `advance(seconds)` moves it on; the viewer calls it
 * every animation frame while playing and shows the frame it lands on. */

export interface PlayerState {
  frame: number;
  playing: boolean;
  /** 1 forward, -1 reverse. */
  direction: 1 | -1;
  fps: number;
  loop: boolean;
}

export class Player {
  state: PlayerState = { frame: 0, playing: false, direction: 1, fps: 30, loop: false };

  constructor(public frameCount = 0) {}

  get frame(): number {
    // Looping keeps the fractional frame in [0, frameCount): rounding up wraps to 0.
    const frame = Math.round(this.state.frame);
    return frame >= this.frameCount ? 0 : frame;
  }

  get last(): number {
    return Math.max(this.frameCount - 1, 0);
  }

  play(direction: 1 | -1 = this.state.direction): void {
    if (this.frameCount < 2) return;
    // Playing from the end restarts from the other end.
    if (!this.state.loop && direction === 1 && this.frame >= this.last) this.state.frame = 0;
    if (!this.state.loop && direction === -1 && this.frame <= 0) this.state.frame = this.last;
    this.state = { ...this.state, playing: true, direction };
  }

  pause(): void {
    this.state = { ...this.state, playing: false, frame: this.frame };
  }

  go(frame: number): void {
    this.state = { ...this.state, frame: Math.min(Math.max(Math.round(frame), 0), this.last) };
  }

  step(by: number): void {
    this.pause();
    this.go(this.frame + by);
  }

  first(): void {
    this.pause();
    this.go(0);
  }

  end(): void {
    this.pause();
    this.go(this.last);
  }

  setSpeed(fps: number): void {
    this.state = { ...this.state, fps: Math.min(Math.max(fps, 0.1), 1000) };
  }

  setLoop(loop: boolean): void {
    this.state = { ...this.state, loop };
  }

  /** Moves a playing player on by `seconds` (none when negative); returns whether the shown
   * frame changed. */
  advance(seconds: number): boolean {
    const s = this.state;
    seconds = Math.max(seconds, 0);
    if (!s.playing || this.frameCount < 2) return false;
    const before = this.frame;
    let frame = s.frame + s.direction * s.fps * seconds;
    const span = this.last;
    if (s.loop) {
      frame = ((frame % (span + 1)) + (span + 1)) % (span + 1);
    } else if (s.direction === 1 ? frame >= span : frame <= 0) {
      // The end it plays towards: stop there (not at the end it starts from).
      frame = s.direction === 1 ? span : 0;
      this.state = { ...s, frame, playing: false };
      return this.frame !== before;
    } else {
      frame = Math.min(Math.max(frame, 0), span);
    }
    this.state = { ...s, frame };
    return this.frame !== before;
  }
}
