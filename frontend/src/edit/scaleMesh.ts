/**
 * Scaling an obstacle: the model places bodies but does not scale them, so a scaled obstacle
 * gets scaled copies of its meshes, written as new BYU files next to the environment, and its
 * bodies name those. Vertices are scaled in the mesh file's own coordinates (a body recentred
 * on its centre of mass grows about it).
 */
import type { MeshBuffer } from "../api/buffers";
import type { MeshGeometry } from "./robotModel";

export type Factors = [number, number, number];

export function scaledMesh(mesh: MeshBuffer, factors: Factors): MeshGeometry {
  const vertices = Array.from(mesh.positions, (v, i) => v * factors[i % 3]!);
  const triangles = Array.from(mesh.indices);
  // A mirror (an odd number of negative factors) turns the triangles inside out: wind back.
  if (factors.filter((f) => f < 0).length % 2 === 1)
    for (let t = 0; t < triangles.length; t += 3)
      [triangles[t + 1], triangles[t + 2]] = [triangles[t + 2]!, triangles[t + 1]!];
  return { vertices, triangles };
}

/** A free file name for a mesh scaled by `factors`: plate-x2-1-1.g, plate-x2-1-1-2.g, ... */
export function scaledName(mesh: string, factors: Factors, taken: readonly string[]): string {
  const dot = mesh.lastIndexOf(".");
  const stem = dot > mesh.lastIndexOf("/") ? mesh.slice(0, dot) : mesh;
  const base = `${stem}-x${factors.map((f) => Number(f.toFixed(3))).join("-")}`;
  for (let k = 1; ; k++) {
    const name = `${base}${k === 1 ? "" : `-${k}`}.g`;
    if (!taken.includes(name)) return name;
  }
}
