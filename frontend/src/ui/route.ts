/** The app's routes (design.md): /login, /workspaces, /workspaces/{id}?env=&map=&path=&query=,
 * /navigator?campus=; anything else goes to the workspaces list. (/render is a page of its own,
 * render.html.) */
import type { Opened } from "../api/workspace";

export type Route =
  | { page: "login"; next: string | null }
  | { page: "workspaces" }
  | { page: "workspace"; id: string; opened: Opened }
  | { page: "navigator"; campus: string | null };

export function parseRoute(pathname: string, search: string): Route {
  const params = new URLSearchParams(search);
  const parts = pathname.split("/").filter(Boolean).map(decodeURIComponent);
  if (parts[0] === "login") return { page: "login", next: params.get("next") };
  if (parts[0] === "navigator") return { page: "navigator", campus: params.get("campus") };
  if (parts[0] === "workspaces" && parts[1] !== undefined) {
    const opened: Opened = {};
    for (const key of ["env", "map", "path", "query"] as const) {
      const value = params.get(key);
      if (value) opened[key] = value;
    }
    return { page: "workspace", id: parts[1], opened };
  }
  return { page: "workspaces" };
}

export function routeUrl(route: Route): string {
  switch (route.page) {
    case "login":
      return route.next ? `/login?next=${encodeURIComponent(route.next)}` : "/login";
    case "workspaces":
      return "/workspaces";
    case "navigator":
      return route.campus ? `/navigator?campus=${encodeURIComponent(route.campus)}` : "/navigator";
    case "workspace": {
      const params = new URLSearchParams();
      for (const key of ["env", "map", "path", "query"] as const) {
        const value = route.opened[key];
        if (value) params.set(key, value);
      }
      const query = params.toString();
      return `/workspaces/${encodeURIComponent(route.id)}${query ? `?${query}` : ""}`;
    }
  }
}
