import { describe, expect, it } from "vitest";
import { requestFromQuery } from "./request";

describe("render requests", () => {
  it("read the URL's query", () => {
    expect(
      requestFromQuery(
        "?workspace=w&env=a.env&map=a.map&width=640&height=480&frame=3&camera=top&ghosts=0&background=102030",
      ),
    ).toEqual({
      workspace: "w",
      files: { env: "a.env", map: "a.map", path: null, query: null },
      width: 640,
      height: 480,
      frame: 3,
      camera: "top",
      ghosts: false,
      background: "#102030",
    });
  });

  it("need a workspace", () => {
    expect(requestFromQuery("?env=a.env")).toBeNull();
  });

  it("reject bad sizes and cameras", () => {
    expect(() => requestFromQuery("?workspace=w&width=0")).toThrow(/size/);
    expect(() => requestFromQuery("?workspace=w&camera=up")).toThrow(/camera/);
    expect(() => requestFromQuery("?workspace=w&frame=x")).toThrow(/frame/);
  });
});
