/**
 * Views over the backend's binary buffers, read by their layouts as data
 * (shared-schema/buffers.json, generated from the backend's own): a magic, a uint32 version,
 * one uint32 per count, then each section as one contiguous little-endian array. Sections
 * are viewed in place, without copying: a million-edge roadmap stays one ArrayBuffer.
 */
import type { BufferLayout, BufferLayouts } from "@vizmo/shared-schema";
import layoutData from "../../../shared-schema/buffers.json";

const LAYOUTS = layoutData as BufferLayouts;
export type BufferKind = keyof BufferLayouts & string;

export class BufferFormatError extends Error {}

const VIEWS = { float32: Float32Array, uint32: Uint32Array, uint8: Uint8Array } as const;
type Dtype = keyof typeof VIEWS;
type View = InstanceType<(typeof VIEWS)[Dtype]>;

/** A buffer's counts by name and its sections by name. */
export interface ReadBuffer {
  counts: Record<string, number>;
  sections: Record<string, View>;
}

/** Reads a buffer of a kind by its layout, checking magic, version and size. */
export function readBuffer(kind: BufferKind, buffer: ArrayBuffer): ReadBuffer {
  const layout: BufferLayout = LAYOUTS[kind]!;
  const { magic, counts: names } = layout;
  const headerBytes = 8 + 4 * names.length;
  if (buffer.byteLength < headerBytes) {
    throw new BufferFormatError(
      `a ${magic} buffer needs ${headerBytes} header bytes, got ${buffer.byteLength}`,
    );
  }
  const found = String.fromCharCode(...new Uint8Array(buffer, 0, 4));
  if (found !== magic)
    throw new BufferFormatError(`expected a ${magic} buffer, got ${JSON.stringify(found)}`);
  const words = new Uint32Array(buffer, 4, 1 + names.length);
  if (words[0] !== layout.version) {
    throw new BufferFormatError(
      `${magic} version ${words[0]} is not supported (${layout.version} is)`,
    );
  }
  const counts = Object.fromEntries(names.map((name, i) => [name, words[i + 1]!]));
  const lengths = layout.sections.map((section) =>
    section.shape.reduce((n, dim) => n * (counts[dim] ?? Number(dim)), 1),
  );
  const total = layout.sections.reduce(
    (bytes, section, i) => bytes + lengths[i]! * VIEWS[section.dtype].BYTES_PER_ELEMENT,
    headerBytes,
  );
  if (total !== buffer.byteLength) {
    throw new BufferFormatError(
      `a ${magic} buffer of these counts has ${total} bytes, got ${buffer.byteLength}`,
    );
  }
  let offset = headerBytes;
  const sections: Record<string, View> = {};
  layout.sections.forEach((section, i) => {
    const View = VIEWS[section.dtype];
    sections[section.name] = new View(buffer, offset, lengths[i]);
    offset += lengths[i]! * View.BYTES_PER_ELEMENT;
  });
  return { counts, sections };
}

function section<D extends Dtype>(
  read: ReadBuffer,
  name: string,
  dtype: D,
): InstanceType<(typeof VIEWS)[D]> {
  const view = read.sections[name];
  if (!(view instanceof VIEWS[dtype])) throw new BufferFormatError(`no ${dtype} section ${name}`);
  return view as InstanceType<(typeof VIEWS)[D]>;
}

export interface MeshBuffer {
  /** (V, 3) vertex positions. */
  positions: Float32Array;
  /** (F, 3) triangle vertex indices. */
  indices: Uint32Array;
}

export function parseMesh(buffer: ArrayBuffer): MeshBuffer {
  const read = readBuffer("mesh", buffer);
  return {
    positions: section(read, "positions", "float32"),
    indices: section(read, "indices", "uint32"),
  };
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
  const read = readBuffer("roadmap", buffer);
  return {
    nodeCount: read.counts["N"]!,
    edgeCount: read.counts["E"]!,
    positions: section(read, "positions", "float32"),
    edges: section(read, "edges", "uint32"),
    components: section(read, "components", "uint32"),
  };
}

export interface RoadmapConfigsBuffer {
  nodeCount: number;
  dofs: number;
  /** (N, D) configuration of each node, radians, in the robot's DOF order. */
  configs: Float32Array;
  /** (N,) the id of each node in its file: what edits name it by. */
  ids: Uint32Array;
}

export function parseRoadmapConfigs(buffer: ArrayBuffer): RoadmapConfigsBuffer {
  const read = readBuffer("roadmap_configs", buffer);
  return {
    nodeCount: read.counts["N"]!,
    dofs: read.counts["D"]!,
    configs: section(read, "configs", "float32"),
    ids: section(read, "ids", "uint32"),
  };
}

export interface PathFramesBuffer {
  frameCount: number;
  bodyCount: number;
  /** (T, B, 7) pose of each scene body per frame: x y z, then quaternion x y z w. */
  poses: Float32Array;
}

export function parsePathFrames(buffer: ArrayBuffer): PathFramesBuffer {
  const read = readBuffer("path_frames", buffer);
  return {
    frameCount: read.counts["T"]!,
    bodyCount: read.counts["B"]!,
    poses: section(read, "poses", "float32"),
  };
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
  const read = readBuffer("roadmap_validity", buffer);
  return {
    nodeCount: read.counts["N"]!,
    edgeCount: read.counts["E"]!,
    nodeValid: section(read, "node_valid", "uint8"),
    edgeValid: section(read, "edge_valid", "uint8"),
  };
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
  const read = readBuffer("roadmap_intermediates", buffer);
  return {
    pointCount: read.counts["K"]!,
    segmentCount: read.counts["S"]!,
    positions: section(read, "positions", "float32"),
    segments: section(read, "segments", "uint32"),
    edges: section(read, "edges", "uint32"),
  };
}
