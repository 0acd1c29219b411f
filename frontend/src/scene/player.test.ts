import { describe, expect, it } from "vitest";
import { Player } from "./player";

describe("Player", () => {
  it("plays forward at its speed and stops at the last frame", () => {
    const p = new Player(10);
    p.setSpeed(10);
    p.play();
    expect(p.advance(0.35)).toBe(true);
    expect(p.frame).toBe(4);
    p.advance(5);
    expect(p.frame).toBe(9);
    expect(p.state.playing).toBe(false);
  });

  it("restarts from the start when played at the end, and plays in reverse", () => {
    const p = new Player(5);
    p.end();
    p.play();
    expect(p.frame).toBe(0);
    p.end();
    p.setSpeed(1);
    p.play(-1);
    p.advance(2);
    expect(p.frame).toBe(2);
  });

  it("wraps around when looping", () => {
    const p = new Player(4);
    p.setLoop(true);
    p.setSpeed(1);
    p.play();
    p.advance(5);
    expect(p.frame).toBe(1);
    expect(p.state.playing).toBe(true);
  });

  it("keeps playing from the start after no time or a clock step back", () => {
    const p = new Player(10);
    p.play();
    p.advance(0);
    p.advance(-0.01);
    expect(p.state.playing).toBe(true);
    p.play(-1);
    p.end();
    p.play(-1);
    p.advance(0);
    expect(p.state.playing).toBe(true);
  });

  it("never shows a frame past the last while looping", () => {
    const p = new Player(10);
    p.setLoop(true);
    p.setSpeed(1);
    p.play();
    p.advance(9.7);
    expect(p.frame).toBe(0);
  });

  it("steps and goes to frames within range", () => {
    const p = new Player(3);
    p.step(5);
    expect(p.frame).toBe(2);
    p.step(-1);
    expect(p.frame).toBe(1);
    p.go(-4);
    expect(p.frame).toBe(0);
  });

  it("does nothing without frames to play", () => {
    const p = new Player(1);
    p.play();
    expect(p.advance(1)).toBe(false);
  });
});
