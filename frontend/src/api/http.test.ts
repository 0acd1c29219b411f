import { describe, expect, it } from "vitest";
import { ApiError, cookie, errorOf, errorText } from "./http";

describe("http", () => {
  it("reads a cookie", () => {
    expect(cookie("vizmo_csrf", "a=1; vizmo_csrf=x%3Dy; b=2")).toBe("x=y");
    expect(cookie("missing", "a=1")).toBeNull();
  });

  it("turns the API's JSON errors into ApiErrors naming the place", async () => {
    const body = { error: "format_error", message: "expected a number", file: "a.env", line: 3 };
    const error = await errorOf(new Response(JSON.stringify(body), { status: 422 }));
    expect([error.status, error.code, error.where]).toEqual([
      422,
      "format_error",
      "a.env:3: expected a number",
    ]);
    const plain = await errorOf(new Response("oops", { status: 502, statusText: "Bad Gateway" }));
    expect(plain.message).toBe("502 Bad Gateway");
  });

  it("says what failed", () => {
    expect(errorText(new ApiError(404, "not_found", "no such file", "x.map"))).toBe(
      "x.map: no such file",
    );
    expect(errorText(new Error("boom"))).toBe("boom");
    expect(errorText("plain")).toBe("plain");
  });
});
