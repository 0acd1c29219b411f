/** The workspace's WebSocket: its events as they happen (files changed, edits, presence, jobs),
 * reconnecting with `?after=<last event>` so that none is missed; and the messages the page
 * sends on it (what the user has selected). */
import type {
  ClientMessage,
  EventMessage,
  HelloMessage,
  ServerMessage,
} from "@vizmo/shared-schema";

const RETRY_MS = [500, 1000, 2000, 5000];

export function socketUrl(workspace: string, after: number | null, origin: string): string {
  const url = new URL(`/ws/workspaces/${encodeURIComponent(workspace)}`, origin);
  url.protocol = url.protocol === "https:" ? "wss:" : "ws:";
  if (after !== null) url.searchParams.set("after", String(after));
  return url.toString();
}

export interface WorkspaceWatch {
  /** Sends a message if the socket is open; whether it was sent. */
  send: (message: ClientMessage) => boolean;
  close: () => void;
}

/** Calls `onEvent` for each event of the workspace (and `onHello` on each connection) until
 * `close` is called. */
export function watchWorkspace(
  workspace: string,
  onEvent: (event: EventMessage) => void,
  onHello: (hello: HelloMessage) => void = () => undefined,
): WorkspaceWatch {
  let socket: WebSocket | null = null;
  let last: number | null = null;
  let attempt = 0;
  let closed = false;
  let timer = 0;

  const connect = () => {
    socket = new WebSocket(socketUrl(workspace, last, location.origin));
    socket.onmessage = (message) => {
      const data = JSON.parse(String(message.data)) as ServerMessage;
      attempt = 0;
      if (data.type === "hello") {
        if (last === null) last = data.last_event;
        onHello(data);
      }
      if (data.type === "event") {
        last = data.id;
        onEvent(data);
      }
    };
    socket.onclose = (close) => {
      // 4401/4404: not logged in, or not a member: retrying will not help.
      if (closed || close.code === 4401 || close.code === 4404) return;
      timer = window.setTimeout(connect, RETRY_MS[Math.min(attempt++, RETRY_MS.length - 1)]);
    };
  };
  connect();
  return {
    send(message) {
      if (socket?.readyState !== WebSocket.OPEN) return false;
      socket.send(JSON.stringify(message));
      return true;
    },
    close() {
      closed = true;
      window.clearTimeout(timer);
      socket?.close();
    },
  };
}
