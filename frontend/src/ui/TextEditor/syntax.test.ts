import { StringStream, type StreamParser } from "@codemirror/language";
import { describe, expect, it } from "vitest";
import { LANGUAGES, PARSERS } from "./syntax";

/** The styled tokens of `text` as `[token, style]`, whitespace left out. */
function tokens<State>(parser: StreamParser<State>, text: string): [string, string][] {
  const state = parser.startState!(2);
  const out: [string, string][] = [];
  for (const line of text.split("\n")) {
    const stream = new StringStream(line, 4, 2);
    while (!stream.eol()) {
      const style = parser.token(stream, state);
      expect(stream.pos).toBeGreaterThan(stream.start);
      if (style !== null) out.push([stream.current(), style]);
      stream.start = stream.pos;
    }
  }
  return out;
}

const styleOf = (found: [string, string][], token: string): string | undefined =>
  found.find(([text]) => text === token)?.[1];

describe("environment files", () => {
  const text = [
    "Boundary Box [-8:8 ; -4:4 ; -8:8]",
    "Multibodies",
    "3",
    "#VIZMO_MOVING Planar Translational",
    "active  # the robot",
    "1",
    "robot.g -c(1 0.55 0 1) Volumetric Rotational",
    "Connections",
    "0 1 Revolute -1:1",
  ].join("\n");
  const found = tokens(PARSERS.env, text);

  it("colors keywords in any case, numbers, separators and mesh names", () => {
    for (const word of ["Boundary", "Box", "Multibodies", "active", "Volumetric", "Revolute"]) {
      expect(styleOf(found, word)).toBe("keyword");
    }
    expect(found.slice(2, 7)).toEqual([
      ["[", "punctuation"],
      ["-8", "number"],
      [":", "punctuation"],
      ["8", "number"],
      [";", "punctuation"],
    ]);
    expect(styleOf(found, "robot.g")).toBe("string");
    expect(styleOf(found, "-c(")).toBe("attributeName");
    expect(styleOf(found, "0.55")).toBe("number");
    expect(styleOf(found, ")")).toBe("punctuation");
  });

  it("keeps the directives and comments out the rest of a line", () => {
    expect(styleOf(found, "#VIZMO_MOVING")).toBe("meta");
    expect(styleOf(found, "Planar")).toBe("keyword");
    expect(styleOf(found, "# the robot")).toBe("comment");
  });

  it("reads a number touching a word as part of the word, as the reader does", () => {
    const words = tokens(PARSERS.env, "2dlink.g 1e5x 7#note");
    expect(words).toEqual([
      ["2dlink.g", "string"],
      ["1e5x", "variableName"],
      ["7#note", "variableName"],
    ]);
  });
});

describe("roadmap files", () => {
  const text = [
    "#####ENVFILESTART#####",
    "Envs/2D/2d.env",
    "#####ENVFILESTOP#####",
    "  #####GRAPHSTART#####",
    "2 2 2",
    "0 0 1.5e+00 -2 1 1 0 1.0 # a comment",
    "#####GRAPHSTOP#####",
  ].join("\n");
  const found = tokens(PARSERS.map, text);

  it("marks the section markers at the start of a line", () => {
    const markers = found.filter(([, style]) => style === "heading").map(([token]) => token);
    expect(markers).toEqual([
      "#####ENVFILESTART#####",
      "#####ENVFILESTOP#####",
      "#####GRAPHSTART#####",
      "#####GRAPHSTOP#####",
    ]);
  });

  it("colors the environment's name, numbers and comments", () => {
    expect(styleOf(found, "Envs/2D/2d.env")).toBe("string");
    expect(styleOf(found, "1.5e+00")).toBe("number");
    expect(styleOf(found, "# a comment")).toBe("comment");
  });

  it("reads a marker after other tokens as a comment, and the legacy header's words", () => {
    expect(tokens(PARSERS.map, "1 #####GRAPHSTOP#####")).toEqual([
      ["1", "number"],
      ["#####GRAPHSTOP#####", "comment"],
    ]);
    const legacy = tokens(PARSERS.map, "Roadmap Version Number 041805");
    expect(legacy.map(([, style]) => style)).toEqual(["keyword", "keyword", "keyword", "number"]);
  });
});

describe("path and query files", () => {
  it("colors a path's version line", () => {
    const found = tokens(PARSERS.path, "VIZMO_PATH_FILE   Path Version 2012\n1\n1\n0 -1.0e+01");
    expect(found.slice(0, 4).map(([, style]) => style)).toEqual([
      "keyword",
      "keyword",
      "keyword",
      "number",
    ]);
    expect(styleOf(found, "-1.0e+01")).toBe("number");
  });

  it("keeps a query's directive and comments out others", () => {
    const found = tokens(PARSERS.query, "#VIZMO_QUERY\n0 1 2\n#VIZMO_COLOR 1 0 0");
    expect(found).toEqual([
      ["#VIZMO_QUERY", "meta"],
      ["0", "number"],
      ["1", "number"],
      ["2", "number"],
      ["#VIZMO_COLOR 1 0 0", "comment"],
    ]);
  });
});

describe("OMPL.app problems", () => {
  const text = [
    "; made by hand",
    "[problem]",
    "name = Maze # a comment",
    "robot=car2_planar_robot.dae",
    "start.x: -3.5",
    "no delimiter here",
  ].join("\n");
  const found = tokens(PARSERS.cfg, text);

  it("colors sections, keys, numbers and values", () => {
    expect(found).toEqual([
      ["; made by hand", "comment"],
      ["[problem]", "heading"],
      ["name ", "propertyName"],
      ["=", "operator"],
      ["Maze", "string"],
      ["# a comment", "comment"],
      ["robot", "propertyName"],
      ["=", "operator"],
      ["car2_planar_robot.dae", "string"],
      ["start.x", "propertyName"],
      [":", "operator"],
      ["-3.5", "number"],
    ]);
  });

  it("starts every line as a key", () => {
    const lines = tokens(PARSERS.cfg, "a=1 2\nb=x");
    expect(lines.map(([, style]) => style)).toEqual([
      "propertyName",
      "operator",
      "number",
      "number",
      "propertyName",
      "operator",
      "string",
    ]);
  });
});

it("defines a language for every format", () => {
  expect(Object.keys(LANGUAGES).sort()).toEqual(["cfg", "env", "map", "path", "query"]);
  expect(LANGUAGES.env.name).toBe("vizmo-env");
});
