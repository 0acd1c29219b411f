import { describe, expect, it } from "vitest";
import { socketUrl } from "./socket";

describe("socket URLs", () => {
  it("use ws(s) on the page's host, resuming after the last event", () => {
    expect(socketUrl("w 1", null, "http://h:8000")).toBe("ws://h:8000/ws/workspaces/w%201");
    expect(socketUrl("w", 7, "https://h")).toBe("wss://h/ws/workspaces/w?after=7");
  });
});
