/** The backend's answer to a text check, as the editor shows it: errors as lint diagnostics
 * at their line (and token), and the counts as one line of text. */
import type { Diagnostic } from "@codemirror/lint";
import type { Text } from "@codemirror/state";
import type { Schema } from "@vizmo/shared-schema";

export type CheckTextResponse = Schema<"CheckTextResponse">;
export type TextError = Schema<"TextError">;

/** The diagnostic of one error: its token when the reader gave a column (up to the next
 * whitespace), else its whole line; an error of no line marks the first line. Lines past the
 * end (a reader reporting "end of file" on the line after the last newline) mark the last. */
export function diagnosticOf(doc: Text, error: TextError): Diagnostic {
  const number = Math.min(Math.max(error.line ?? 1, 1), doc.lines);
  const line = doc.line(number);
  let from = line.from;
  let to = line.to;
  if (error.column !== null && error.column >= 1) {
    from = Math.min(line.from + error.column - 1, line.to);
    const rest = line.text.slice(from - line.from);
    to = from + (rest.match(/^\S*/)?.[0].length ?? 0);
  }
  return { from, to, severity: "error", message: error.message, source: "check" };
}

export function diagnosticsOf(doc: Text, errors: readonly TextError[]): Diagnostic[] {
  return errors.map((error) => diagnosticOf(doc, error));
}

/** "Line 3: message" (or the message alone for an error of the whole text). */
export function errorLabel(error: TextError): string {
  if (error.line === null) return error.message;
  const column = error.column === null ? "" : `:${error.column}`;
  return `Line ${error.line}${column}: ${error.message}`;
}

/** The counts of a summary as `vizmo info` names them, "environment: multibodies 3, robots 1,
 * ..., dofs 6": numbers and lists of numbers (one per robot); names and boxes are left out. */
export function summaryText(summary: Record<string, unknown>): string {
  const parts: string[] = [];
  for (const [key, value] of Object.entries(summary)) {
    const numbers = Array.isArray(value) ? value : [value];
    if (key === "kind" || numbers.length === 0) continue;
    if (numbers.every((item) => typeof item === "number")) {
      parts.push(`${key.replaceAll("_", " ")} ${numbers.join(" ")}`);
    }
  }
  const kind = typeof summary.kind === "string" ? summary.kind : "file";
  return parts.length === 0 ? kind : `${kind}: ${parts.join(", ")}`;
}
