import { Text } from "@codemirror/state";
import { describe, expect, it } from "vitest";
import { diagnosticOf, diagnosticsOf, errorLabel, summaryText, type TextError } from "./checks";

const doc = Text.of(["Multibodies", "3", "plate.g 0 -0.75 zero 0 0 0", ""]);
const error = (line: number | null, column: number | null, message = "bad"): TextError => ({
  line,
  column,
  message,
});

describe("diagnostics", () => {
  it("mark the token at the error's column", () => {
    const found = diagnosticOf(doc, error(3, 17, "bad number"));
    const line = doc.line(3);
    expect(doc.sliceString(found.from, found.to)).toBe("zero");
    expect(found.from).toBe(line.from + 16);
    expect(found).toMatchObject({ severity: "error", message: "bad number" });
  });

  it("mark the whole line without a column", () => {
    const found = diagnosticOf(doc, error(3, null));
    expect(doc.sliceString(found.from, found.to)).toBe("plate.g 0 -0.75 zero 0 0 0");
  });

  it("stay inside the document", () => {
    const past = diagnosticOf(doc, error(9, 4));
    expect([past.from, past.to]).toEqual([doc.length, doc.length]);
    const wide = diagnosticOf(doc, error(2, 40));
    expect([wide.from, wide.to]).toEqual([doc.line(2).to, doc.line(2).to]);
    const whole = diagnosticOf(doc, error(null, null));
    expect(doc.sliceString(whole.from, whole.to)).toBe("Multibodies");
    const empty = diagnosticOf(Text.empty, error(1, 1));
    expect([empty.from, empty.to]).toEqual([0, 0]);
  });

  it("keep the order of the errors", () => {
    const found = diagnosticsOf(doc, [error(2, null, "first"), error(1, null, "second")]);
    expect(found.map((d) => d.message)).toEqual(["first", "second"]);
  });
});

it("labels an error with its line and column", () => {
  expect(errorLabel(error(3, 17, "bad number"))).toBe("Line 3:17: bad number");
  expect(errorLabel(error(8, null, "no graph"))).toBe("Line 8: no graph");
  expect(errorLabel(error(null, null, "cannot read"))).toBe("cannot read");
});

describe("summaries", () => {
  it("list the counts of vizmo info", () => {
    const environment = {
      kind: "environment",
      multibodies: 3,
      robots: 1,
      dofs: [6, 3],
      boundary: { shape: "box", ranges: [[-8, 8]] },
      meshes: 2,
    };
    expect(summaryText(environment)).toBe(
      "environment: multibodies 3, robots 1, dofs 6 3, meshes 2",
    );
    const roadmap = { kind: "roadmap", connected_components: 1, env_file: "narrow.env" };
    expect(summaryText(roadmap)).toBe("roadmap: connected components 1");
  });

  it("leave out empty lists and fall back to the kind", () => {
    expect(summaryText({ kind: "environment", dofs: [] })).toBe("environment");
    expect(summaryText({})).toBe("file");
  });
});
