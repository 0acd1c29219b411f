/**
 * Compile-time checks of the generated types (`tsc --noEmit` fails if one does not hold):
 * the message unions narrow on `type`, and the literal types the client relies on survive
 * the generation. They name only what exists today, so adding messages, event kinds or
 * dtypes needs no change here.
 */
import type {
  BufferDtype,
  BufferLayouts,
  ClientMessageOf,
  ClientMessageType,
  EventKind,
  ServerMessageOf,
  ServerMessageType,
} from "./index";

type Expect<T extends true> = T;
/** Every member of `Part` is one of `Whole` and `Whole` is a union of literals (not string). */
type Includes<Whole, Part> = [Part] extends [Whole] ? (string extends Whole ? false : true) : false;
type NotNever<T> = [T] extends [never] ? false : true;

export type Checks = [
  Expect<Includes<ClientMessageType, "ping" | "scene_edit">>,
  Expect<Includes<ServerMessageType, "hello" | "event" | "error" | "pong">>,
  Expect<NotNever<ClientMessageOf<"scene_edit">["edit"]>>,
  Expect<NotNever<ServerMessageOf<"hello">["last_event"]>>,
  Expect<NotNever<ServerMessageOf<"event">["payload"]>>,
  Expect<Includes<EventKind, "files_changed" | "presence" | "scene_edit">>,
  Expect<Includes<BufferDtype, "float32" | "uint32">>,
  Expect<NotNever<BufferLayouts[string]["sections"][number]["shape"]>>,
];
