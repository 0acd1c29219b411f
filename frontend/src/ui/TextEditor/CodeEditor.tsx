/** CodeMirror 6 as a controlled React component: the text, its format's syntax colors, and
 * the errors of a check marked on their lines (in the text and in the gutter). */
import { useComputedColorScheme } from "@mantine/core";
import { syntaxHighlighting } from "@codemirror/language";
import { lintGutter, setDiagnostics } from "@codemirror/lint";
import { Compartment, EditorState } from "@codemirror/state";
import { EditorView } from "@codemirror/view";
import { basicSetup } from "codemirror";
import { useEffect, useRef } from "react";
import { diagnosticsOf, type TextError } from "./checks";
import { LANGUAGES, textHighlight } from "./syntax";
import type { TextFormat } from "./textFiles";

/** The errors the backend found in one text. */
export interface CheckedText {
  text: string;
  errors: readonly TextError[];
}

interface Props {
  value: string;
  format: TextFormat;
  /** The latest check: its errors are marked while the text is the one checked (until then
   * the marks of the previous check move with the edits). */
  checked: CheckedText | null;
  onChange: (text: string) => void;
}

function theme(dark: boolean) {
  return EditorView.theme(
    {
      "&": {
        height: "55vh",
        fontSize: "13px",
        color: "var(--mantine-color-text)",
        backgroundColor: "var(--mantine-color-body)",
        border: "1px solid var(--mantine-color-default-border)",
        borderRadius: "var(--mantine-radius-sm)",
      },
      ".cm-scroller": { fontFamily: "var(--mantine-font-family-monospace)" },
      ".cm-gutters": {
        backgroundColor: "var(--mantine-color-default)",
        color: "var(--mantine-color-dimmed)",
        borderRight: "1px solid var(--mantine-color-default-border)",
      },
      ".cm-activeLine, .cm-activeLineGutter": {
        backgroundColor: "var(--mantine-color-default-hover)",
      },
      "&.cm-focused .cm-cursor": { borderLeftColor: "var(--mantine-color-text)" },
    },
    { dark },
  );
}

export function CodeEditor({ value, format, checked, onChange }: Props) {
  const dark = useComputedColorScheme("dark") === "dark";
  const host = useRef<HTMLDivElement | null>(null);
  const view = useRef<EditorView | null>(null);
  const language = useRef(new Compartment());
  const themed = useRef(new Compartment());
  const changed = useRef(onChange);
  changed.current = onChange;

  // The view is made once per mount; the props below reach it as transactions.
  useEffect(() => {
    const editor = new EditorView({
      parent: host.current!,
      state: EditorState.create({
        doc: value,
        extensions: [
          basicSetup,
          lintGutter(),
          syntaxHighlighting(textHighlight),
          language.current.of(LANGUAGES[format]),
          themed.current.of(theme(dark)),
          EditorView.updateListener.of((update) => {
            if (update.docChanged) changed.current(update.state.doc.toString());
          }),
        ],
      }),
    });
    view.current = editor;
    return () => {
      editor.destroy();
      view.current = null;
    };
  }, []);

  useEffect(() => {
    const editor = view.current!;
    if (editor.state.doc.toString() === value) return;
    editor.dispatch({ changes: { from: 0, to: editor.state.doc.length, insert: value } });
    editor.dispatch(setDiagnostics(editor.state, []));
  }, [value]);

  useEffect(() => {
    view.current!.dispatch({ effects: language.current.reconfigure(LANGUAGES[format]) });
  }, [format]);

  useEffect(() => {
    view.current!.dispatch({ effects: themed.current.reconfigure(theme(dark)) });
  }, [dark]);

  useEffect(() => {
    const editor = view.current!;
    if (checked === null || editor.state.doc.toString() !== checked.text) return;
    editor.dispatch(setDiagnostics(editor.state, diagnosticsOf(editor.state.doc, checked.errors)));
  }, [checked]);

  return <div ref={host} data-testid="text-editor" />;
}
