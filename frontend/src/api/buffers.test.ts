import { describe, expect, it } from "vitest";
import layouts from "../../../shared-schema/buffers.json";
import {
  BufferFormatError,
  parseMesh,
  parsePathFrames,
  parseRoadmap,
  parseRoadmapConfigs,
  parseRoadmapValidity,
  readBuffer,
  type BufferKind,
} from "./buffers";

function buffer(magic: string, counts: number[], ...sections: ArrayBufferView[]): ArrayBuffer {
  const size = 8 + 4 * counts.length + sections.reduce((n, s) => n + s.byteLength, 0);
  const out = new Uint8Array(size);
  out.set(new TextEncoder().encode(magic), 0);
  new DataView(out.buffer).setUint32(4, 1, true);
  counts.forEach((c, i) => new DataView(out.buffer).setUint32(8 + 4 * i, c, true));
  let offset = 8 + 4 * counts.length;
  for (const s of sections) {
    out.set(new Uint8Array(s.buffer, s.byteOffset, s.byteLength), offset);
    offset += s.byteLength;
  }
  return out.buffer;
}

describe("buffers", () => {
  it("views a roadmap's sections in place", () => {
    const data = buffer(
      "VZRM",
      [2, 1],
      Float32Array.of(0, 1, 2, 3, 4, 5),
      Uint32Array.of(0, 1),
      Uint32Array.of(0, 0),
    );
    const roadmap = parseRoadmap(data);
    expect(roadmap.nodeCount).toBe(2);
    expect(Array.from(roadmap.positions)).toEqual([0, 1, 2, 3, 4, 5]);
    expect(Array.from(roadmap.edges)).toEqual([0, 1]);
    expect(roadmap.positions.buffer).toBe(data);
  });

  it("reads meshes, path frames and validity", () => {
    expect(parseMesh(buffer("VZMS", [1, 0], Float32Array.of(1, 2, 3))).positions.length).toBe(3);
    expect(parsePathFrames(buffer("VZPF", [1, 1], new Float32Array(7))).frameCount).toBe(1);
    const validity = parseRoadmapValidity(
      buffer("VZRV", [2, 1], Uint8Array.of(1, 0), Uint8Array.of(0)),
    );
    expect(Array.from(validity.nodeValid)).toEqual([1, 0]);
    expect(Array.from(validity.edgeValid)).toEqual([0]);
  });

  it("reads node configurations with their ids", () => {
    const data = buffer("VZRC", [2, 1], Float32Array.of(0.5, -1), Uint32Array.of(7, 40));
    const read = parseRoadmapConfigs(data);
    expect(Array.from(read.configs)).toEqual([0.5, -1]);
    expect(Array.from(read.ids)).toEqual([7, 40]);
  });

  it("refuses the wrong magic, version or size", () => {
    expect(() => parseRoadmap(buffer("VZMS", [0, 0]))).toThrow(BufferFormatError);
    const old = buffer("VZRM", [0, 0]);
    new DataView(old).setUint32(4, 2, true);
    expect(() => parseRoadmap(old)).toThrow(/version 2/);
    expect(() => parseRoadmap(buffer("VZRM", [1, 0], Float32Array.of(0, 0)))).toThrow(
      /has 32 bytes, got 24/,
    );
    expect(() => parseRoadmap(new ArrayBuffer(4))).toThrow(/header/);
  });
});

describe("layouts", () => {
  it("read an empty buffer of every kind the backend writes", () => {
    for (const [kind, layout] of Object.entries(layouts)) {
      const read = readBuffer(
        kind as BufferKind,
        buffer(
          layout.magic,
          layout.counts.map(() => 0),
        ),
      );
      expect(Object.keys(read.sections)).toEqual(layout.sections.map((s) => s.name));
    }
  });
});
