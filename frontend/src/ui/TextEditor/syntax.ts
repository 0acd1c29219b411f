/** Syntax colors for the text formats (shared/formats.md): stream tokenizers, one per format,
 * that follow the readers' token rules, and a highlight style in the app's theme colors.
 *
 * PMPL formats: tokens are split by whitespace, and brackets, semicolons and colons may touch
 * numbers (`[-8:8`); a `#` where a token would start comments out the rest of the line, except
 * the directives a format keeps (`#VIZMO_COLOR`) and a roadmap's section markers
 * (`#####GRAPHSTART#####`) at the start of a line; keywords are case-insensitive. OMPL.app
 * problems are INI files: `[section]` lines and `key=value` (or `key:value`) lines, with `#`
 * starting a comment anywhere and `;` at the start of a line. */
import {
  HighlightStyle,
  StreamLanguage,
  type Language,
  type StreamParser,
  type StringStream,
} from "@codemirror/language";
import { tags } from "@lezer/highlight";
import type { TextFormat } from "./textFiles";

/** A number that is a whole token: followed by whitespace, a separator or the line's end. */
const NUMBER = /^[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?(?=[\s[\];:()]|$)/;
const SEPARATOR = /^[[\];:()]/;
const WORD_CHARACTER = /[^\s[\];:()]/;
/** A body option's opening, `-c(`, `-t(` or `-a(`. */
const OPTION = /^-[A-Za-z]\(/;
const MARKER = /^#####[A-Za-z]+#####/;
/** A word naming a file: a mesh of an environment, the environment of a roadmap. */
const FILE_NAME = /\.[A-Za-z][A-Za-z0-9]*$/;

const words = (text: string): ReadonlySet<string> => new Set(text.toLowerCase().split(/\s+/));

/** The words env.py reads in every era (with PMPL's `Unknown Joint Type` and `Pasive`). */
const ENV_KEYWORDS = words(`
  Boundary Box Box2D Sphere Sphere2D PositionRes PositionResFactor Orientation TimeRes RDRes
  Multibodies Obstacles Active Passive Pasive Internal Surface NonHolonomic VelocityBounds
  Controls Adjacencies Connections Connection Planar Volumetric Translational Rotational Fixed
  Joint Revolute Spherical Prismatic NonActuated Actuated Unknown Type MultiBody FreeBody
  FixedBody COM None`);

interface PmplWords {
  keywords: ReadonlySet<string>;
  /** Comment-like words the reader keeps as tokens. */
  directives: ReadonlySet<string>;
  /** Whether `#####NAME#####` at the start of a line is a section marker. */
  markers: boolean;
}

/** The stream tokenizers keep no state between tokens: every token is known from its text. */
type NoState = Record<string, never>;

function pmplToken(stream: StringStream, spec: PmplWords): string | null {
  if (stream.eatSpace()) return null;
  if (stream.peek() === "#") {
    const atLineStart = stream.string.slice(0, stream.pos).trim() === "";
    if (spec.markers && atLineStart && stream.match(MARKER)) {
      stream.eatWhile(/\S/);
      return "heading";
    }
    const word = stream.string.slice(stream.pos).match(/^\S+/)?.[0] ?? "#";
    if (spec.directives.has(word.toUpperCase())) {
      stream.pos += word.length;
      return "meta";
    }
    stream.skipToEnd();
    return "comment";
  }
  if (stream.match(OPTION)) return "attributeName";
  if (stream.match(NUMBER)) return "number";
  if (stream.match(SEPARATOR)) return "punctuation";
  stream.eatWhile(WORD_CHARACTER);
  const text = stream.current();
  if (spec.keywords.has(text.toLowerCase())) return "keyword";
  return FILE_NAME.test(text) ? "string" : "variableName";
}

function pmpl(name: string, spec: PmplWords): StreamParser<NoState> {
  return { name, startState: () => ({}), token: (stream) => pmplToken(stream, spec) };
}

interface IniState {
  /** Past the line's `=` (or `:`): the rest of the line is its value. */
  value: boolean;
}

const INI_NUMBER = /^[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?(?=\s|#|$)/;

function iniToken(stream: StringStream, state: IniState): string | null {
  if (stream.sol()) state.value = false;
  if (stream.eatSpace()) return null;
  const atLineStart = stream.string.slice(0, stream.pos).trim() === "";
  if (stream.peek() === "#" || (atLineStart && stream.peek() === ";")) {
    stream.skipToEnd();
    return "comment";
  }
  if (state.value) {
    if (stream.match(INI_NUMBER)) return "number";
    stream.eatWhile(/[^\s#]/);
    return "string";
  }
  if (atLineStart && stream.match(/^\[[^\]#]*\]/)) return "heading";
  if (stream.eat(/[=:]/)) {
    state.value = true;
    return "operator";
  }
  stream.eatWhile(/[^=:#]/);
  return /^[=:]/.test(stream.string.slice(stream.pos)) ? "propertyName" : null;
}

const cfgParser: StreamParser<IniState> = {
  name: "ompl-cfg",
  startState: () => ({ value: false }),
  token: iniToken,
};

/** The tokenizers by format (exported for their tests). */
export const PARSERS = {
  env: pmpl("vizmo-env", {
    keywords: ENV_KEYWORDS,
    directives: new Set(["#VIZMO_COLOR", "#VIZMO_MOVING"]),
    markers: false,
  }),
  map: pmpl("vizmo-map", {
    keywords: words("Roadmap Version Number"),
    directives: new Set(),
    markers: true,
  }),
  path: pmpl("vizmo-path", {
    keywords: words("VIZMO_PATH_FILE Path Version"),
    directives: new Set(),
    markers: false,
  }),
  query: pmpl("vizmo-query", {
    keywords: new Set(),
    directives: new Set(["#VIZMO_QUERY"]),
    markers: false,
  }),
  cfg: cfgParser,
} satisfies Record<TextFormat, StreamParser<NoState> | StreamParser<IniState>>;

export const LANGUAGES: Record<TextFormat, Language> = {
  env: StreamLanguage.define(PARSERS.env),
  map: StreamLanguage.define(PARSERS.map),
  path: StreamLanguage.define(PARSERS.path),
  query: StreamLanguage.define(PARSERS.query),
  cfg: StreamLanguage.define(PARSERS.cfg),
};

/** Mantine's `*-text` colors, which follow the light or dark color scheme. */
export const textHighlight = HighlightStyle.define([
  { tag: tags.keyword, color: "var(--mantine-color-blue-text)", fontWeight: "600" },
  { tag: tags.number, color: "var(--mantine-color-orange-text)" },
  { tag: tags.comment, color: "var(--mantine-color-dimmed)", fontStyle: "italic" },
  { tag: tags.string, color: "var(--mantine-color-green-text)" },
  { tag: tags.meta, color: "var(--mantine-color-grape-text)" },
  { tag: tags.heading, color: "var(--mantine-color-cyan-text)", fontWeight: "600" },
  { tag: tags.attributeName, color: "var(--mantine-color-teal-text)" },
  { tag: tags.propertyName, color: "var(--mantine-color-indigo-text)" },
  { tag: [tags.punctuation, tags.operator], color: "var(--mantine-color-dimmed)" },
]);
