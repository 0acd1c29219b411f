import { fileURLToPath } from "node:url";
import react from "@vitejs/plugin-react";
import { defineConfig } from "vitest/config";

const here = (path: string): string => fileURLToPath(new URL(path, import.meta.url));

/** Two pages: the app (index.html) and the render-only page (render.html) that the
 * server-side snapshot renderer loads; the latter carries no UI code. */
export default defineConfig({
  plugins: [react()],
  resolve: {
    alias: { "@vizmo/shared-schema": here("../shared-schema/ts/index.ts") },
  },
  build: {
    outDir: "dist",
    emptyOutDir: true,
    chunkSizeWarningLimit: 2000,
    rollupOptions: { input: { app: here("index.html"), render: here("render.html") } },
  },
  server: {
    proxy: {
      "/api": "http://127.0.0.1:8000",
      "/ws": { target: "ws://127.0.0.1:8000", ws: true },
    },
  },
  test: { include: ["src/**/*.test.ts"], environment: "node" },
});
