import { describe, expect, it } from "vitest";
import { parseRoute, routeUrl } from "./route";

describe("routes", () => {
  it("parses the SPA's routes", () => {
    expect(parseRoute("/login", "?next=%2Fworkspaces%2Fa")).toEqual({
      page: "login",
      next: "/workspaces/a",
    });
    expect(parseRoute("/workspaces", "")).toEqual({ page: "workspaces" });
    expect(parseRoute("/", "")).toEqual({ page: "workspaces" });
    expect(parseRoute("/elsewhere", "")).toEqual({ page: "workspaces" });
    expect(parseRoute("/workspaces/w1", "?env=a%2Fb.env&map=m.map&bogus=1")).toEqual({
      page: "workspace",
      id: "w1",
      opened: { env: "a/b.env", map: "m.map" },
    });
  });

  it("takes the navigator's campus", () => {
    expect(parseRoute("/navigator", "")).toEqual({ page: "navigator", campus: null });
    const route = { page: "navigator" as const, campus: "Demo campus" };
    const url = new URL(routeUrl(route), "http://x");
    expect(parseRoute(url.pathname, url.search)).toEqual(route);
  });

  it("writes back what it parses", () => {
    const route = {
      page: "workspace" as const,
      id: "w 1",
      opened: { env: "a/b.env", query: "q.query" },
    };
    const url = new URL(routeUrl(route), "http://x");
    expect(parseRoute(url.pathname, url.search)).toEqual(route);
  });
});
