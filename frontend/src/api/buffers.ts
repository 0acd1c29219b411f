/**
 * Views over the backend's binary buffers (layouts: shared-schema/buffers.json). Each
 * section is viewed in place, without copying: a million-edge roadmap stays one ArrayBuffer.
 */

const HEADER_BYTES = 4 + 4;

export class BufferFormatError extends Error {}

function header(buffer: ArrayBuffer, magic: string, counts: number): Uint32Array {
  const need = HEADER_BYTES + 4 * counts;
  if (buffer.byteLength < need) {
    throw new BufferFormatError(
      `a ${magic} buffer needs ${need} header bytes, got ${buffer.byteLength}`,
    );
  }
  const found = String.fromCharCode(...new Uint8Array(buffer, 0, 4));
  if (found !== magic)
    throw new BufferFormatError(`expected a ${magic} buffer, got ${JSON.stringify(found)}`);
  const words = new Uint32Array(buffer, 4, 1 + counts);
  if (words[0] !== 1)
    throw new BufferFormatError(`${magic} version ${words[0]} is not supported (1 is)`);
  return words.subarray(1);
}

/** Reads consecutive sections, checking the total size at the end. */
class Sections {
  private offset: number;
  constructor(
    private readonly buffer: ArrayBuffer,
    private readonly magic: string,
    counts: number,
  ) {
    this.offset = HEADER_BYTES + 4 * counts;
  }
  float32(length: number): Float32Array {
    const view = new Float32Array(this.buffer, this.offset, length);
    this.offset += 4 * length;
    return view;
  }
  uint32(length: number): Uint32Array {
    const view = new Uint32Array(this.buffer, this.offset, length);
    this.offset += 4 * length;
    return view;
  }
  uint8(length: number): Uint8Array {
    const view = new Uint8Array(this.buffer, this.offset, length);
    this.offset += length;
    return view;
  }
  end(): void {
    if (this.offset !== this.buffer.byteLength) {
      throw new BufferFormatError(
        `a ${this.magic} buffer of these counts has ${this.offset} bytes, got ${this.buffer.byteLength}`,
      );
    }
  }
  /** Throws a clear error instead of the RangeError of a view past the end. */
  need(bytes: number): void {
    if (this.offset + bytes > this.buffer.byteLength) {
      throw new BufferFormatError(
        `a ${this.magic} buffer of these counts needs ${this.offset + bytes} bytes, got ${this.buffer.byteLength}`,
      );
    }
  }
}

export interface MeshBuffer {
  /** (V, 3) vertex positions. */
  positions: Float32Array;
  /** (F, 3) triangle vertex indices. */
  indices: Uint32Array;
}

export function parseMesh(buffer: ArrayBuffer): MeshBuffer {
  const [v = 0, f = 0] = header(buffer, "VZMS", 2);
  const s = new Sections(buffer, "VZMS", 2);
  s.need(12 * v + 12 * f);
  const out = { positions: s.float32(3 * v), indices: s.uint32(3 * f) };
  s.end();
  return out;
}

export interface RoadmapBuffer {
  nodeCount: number;
  edgeCount: number;
  /** (N, 3) world position of each node's anchor body. */
  positions: Float32Array;
  /** (E, 2) node rows of each connected pair, once. */
  edges: Uint32Array;
  /** (N) component of each node, 0 = the largest. */
  components: Uint32Array;
}

export function parseRoadmap(buffer: ArrayBuffer): RoadmapBuffer {
  const [n = 0, e = 0] = header(buffer, "VZRM", 2);
  const s = new Sections(buffer, "VZRM", 2);
  s.need(16 * n + 8 * e);
  const out = {
    nodeCount: n,
    edgeCount: e,
    positions: s.float32(3 * n),
    edges: s.uint32(2 * e),
    components: s.uint32(n),
  };
  s.end();
  return out;
}

export interface RoadmapConfigsBuffer {
  nodeCount: number;
  dofs: number;
  /** (N, D) configuration of each node, radians, in the robot's DOF order. */
  configs: Float32Array;
}

export function parseRoadmapConfigs(buffer: ArrayBuffer): RoadmapConfigsBuffer {
  const [n = 0, d = 0] = header(buffer, "VZRC", 2);
  const s = new Sections(buffer, "VZRC", 2);
  s.need(4 * n * d);
  const out = { nodeCount: n, dofs: d, configs: s.float32(n * d) };
  s.end();
  return out;
}

export interface PathFramesBuffer {
  frameCount: number;
  bodyCount: number;
  /** (T, B, 7) pose of each scene body per frame: x y z, then quaternion x y z w. */
  poses: Float32Array;
}

export function parsePathFrames(buffer: ArrayBuffer): PathFramesBuffer {
  const [t = 0, b = 0] = header(buffer, "VZPF", 2);
  const s = new Sections(buffer, "VZPF", 2);
  s.need(28 * t * b);
  const out = { frameCount: t, bodyCount: b, poses: s.float32(7 * t * b) };
  s.end();
  return out;
}

export interface RoadmapValidityBuffer {
  nodeCount: number;
  edgeCount: number;
  /** (N) 1 where the node's configuration is valid. */
  nodeValid: Uint8Array;
  /** (E) 1 where the edge (in the roadmap buffer's edge order) is valid by the local planner. */
  edgeValid: Uint8Array;
}

export function parseRoadmapValidity(buffer: ArrayBuffer): RoadmapValidityBuffer {
  const [n = 0, e = 0] = header(buffer, "VZRV", 2);
  const s = new Sections(buffer, "VZRV", 2);
  s.need(n + e);
  const out = { nodeCount: n, edgeCount: e, nodeValid: s.uint8(n), edgeValid: s.uint8(e) };
  s.end();
  return out;
}

export interface RoadmapIntermediatesBuffer {
  pointCount: number;
  segmentCount: number;
  /** (K, 3) world positions of the edges' intermediate configurations. */
  positions: Float32Array;
  /** (S, 2) indices into [the N node positions, then these K points]: the polylines. */
  segments: Uint32Array;
  /** (S) the roadmap edge (row of its edge pairs) each segment belongs to. */
  edges: Uint32Array;
}

export function parseRoadmapIntermediates(buffer: ArrayBuffer): RoadmapIntermediatesBuffer {
  const [k = 0, n = 0] = header(buffer, "VZRI", 2);
  const s = new Sections(buffer, "VZRI", 2);
  s.need(12 * k + 12 * n);
  const out = {
    pointCount: k,
    segmentCount: n,
    positions: s.float32(3 * k),
    segments: s.uint32(2 * n),
    edges: s.uint32(n),
  };
  s.end();
  return out;
}
