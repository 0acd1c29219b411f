/** The environment's bodies as three.js meshes: one BufferGeometry per mesh key (shared by the
 * bodies that use it), one Mesh per body, placed by the matrix the backend sends. */
import * as THREE from "three";
import type { SceneDocument } from "@vizmo/shared-schema";
import type { MeshBuffer } from "../api/buffers";
import { COLLISION_COLOR } from "./colors";

export type RenderMode = "solid" | "wire" | "hidden";
export type BodyColoring = "file" | "colormap";

/** A perceptually ordered map (viridis-like) for coloring bodies by index. */
const COLORMAP: readonly [number, number, number][] = [
  [0.267, 0.005, 0.329],
  [0.229, 0.322, 0.546],
  [0.128, 0.567, 0.551],
  [0.369, 0.789, 0.383],
  [0.993, 0.906, 0.144],
];

export function colormap(t: number): [number, number, number] {
  const x = Math.min(Math.max(t, 0), 1) * (COLORMAP.length - 1);
  const i = Math.min(Math.floor(x), COLORMAP.length - 2);
  const f = x - i;
  const a = COLORMAP[i]!;
  const b = COLORMAP[i + 1]!;
  return [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f];
}

export function meshGeometry(mesh: MeshBuffer): THREE.BufferGeometry {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(mesh.positions, 3));
  geometry.setIndex(new THREE.BufferAttribute(mesh.indices, 1));
  geometry.computeVertexNormals();
  geometry.computeBoundingSphere();
  return geometry;
}

interface Body {
  mesh: THREE.Mesh<THREE.BufferGeometry, THREE.MeshLambertMaterial>;
  fileColor: THREE.Color;
  opacity: number;
  mode: RenderMode;
  colliding: boolean;
}

export class BodiesLayer {
  readonly group = new THREE.Group();
  readonly geometries = new Map<string, THREE.BufferGeometry>();
  private bodies: Body[] = [];
  private coloring: BodyColoring = "file";

  constructor() {
    this.group.name = "bodies";
  }

  load(document: SceneDocument, meshes: ReadonlyMap<string, MeshBuffer>): void {
    this.clear();
    for (const [key, buffer] of meshes) this.geometries.set(key, meshGeometry(buffer));
    const matrix = new THREE.Matrix4();
    this.bodies = document.bodies.map((body) => {
      const geometry = this.geometries.get(body.mesh) ?? new THREE.BufferGeometry();
      const [r = 0.6, g = 0.6, b = 0.6, a = 1] = body.color;
      const material = new THREE.MeshLambertMaterial({
        color: new THREE.Color().setRGB(r, g, b, THREE.SRGBColorSpace),
        transparent: a < 1,
        opacity: a,
        side: THREE.DoubleSide,
        flatShading: true,
      });
      const mesh = new THREE.Mesh(geometry, material);
      mesh.name = body.name;
      matrix.fromArray(body.matrix);
      matrix.decompose(mesh.position, mesh.quaternion, mesh.scale);
      this.group.add(mesh);
      return {
        mesh,
        fileColor: material.color.clone(),
        opacity: a,
        mode: "solid",
        colliding: false,
      };
    });
  }

  get count(): number {
    return this.bodies.length;
  }

  meshOf(index: number): THREE.Mesh | null {
    return this.bodies[index]?.mesh ?? null;
  }

  modeOf(index: number): RenderMode {
    return this.bodies[index]?.mode ?? "hidden";
  }

  setMode(indices: readonly number[], mode: RenderMode): void {
    for (const i of indices) {
      const body = this.bodies[i];
      if (body === undefined) continue;
      body.mode = mode;
      body.mesh.visible = mode !== "hidden";
      body.mesh.material.wireframe = mode === "wire";
    }
  }

  setColor(indices: readonly number[], rgb: [number, number, number]): void {
    for (const i of indices) {
      const body = this.bodies[i];
      if (body === undefined) continue;
      body.fileColor.setRGB(...rgb, THREE.SRGBColorSpace);
      this.paint(i);
    }
  }

  /** The body's own color (not the collision red), sRGB. */
  colorOf(index: number): [number, number, number] | null {
    const color = this.bodies[index]?.fileColor;
    if (color === undefined) return null;
    const out = color.getRGB({ r: 0, g: 0, b: 0 }, THREE.SRGBColorSpace);
    return [out.r, out.g, out.b];
  }

  setColoring(coloring: BodyColoring): void {
    this.coloring = coloring;
    this.bodies.forEach((_, i) => this.paint(i));
  }

  /** Paints the given bodies in the collision red (collision) and the others back in their colors. */
  setColliding(colliding: ReadonlySet<number>): void {
    this.bodies.forEach((body, i) => {
      const now = colliding.has(i);
      if (now !== body.colliding) {
        body.colliding = now;
        this.paint(i);
      }
    });
  }

  collidingCount(): number {
    return this.bodies.reduce((n, b) => n + (b.colliding && b.mode !== "hidden" ? 1 : 0), 0);
  }

  /** Poses every body from a (B, 7) slice of a path frames buffer: x y z, qx qy qz qw. */
  setPoses(poses: Float32Array, offset: number): void {
    this.bodies.forEach((body, i) => {
      const o = offset + 7 * i;
      body.mesh.position.set(poses[o]!, poses[o + 1]!, poses[o + 2]!);
      body.mesh.quaternion.set(poses[o + 3]!, poses[o + 4]!, poses[o + 5]!, poses[o + 6]!);
    });
  }

  /** Poses some bodies by matrices (16 numbers each, column-major), body index -> matrix. */
  setMatrices(matrices: ReadonlyMap<number, ArrayLike<number>>): void {
    const matrix = new THREE.Matrix4();
    for (const [index, elements] of matrices) {
      const mesh = this.bodies[index]?.mesh;
      if (mesh === undefined) continue;
      matrix.fromArray(Array.from(elements));
      matrix.decompose(mesh.position, mesh.quaternion, mesh.scale);
    }
  }

  /** The world matrix of each body, current pose. */
  matrixOf(index: number, out: THREE.Matrix4): THREE.Matrix4 {
    const mesh = this.bodies[index]?.mesh;
    if (mesh === undefined) return out.identity();
    return out.compose(mesh.position, mesh.quaternion, mesh.scale);
  }

  private paint(index: number): void {
    const body = this.bodies[index];
    if (body === undefined) return;
    const material = body.mesh.material;
    if (body.colliding) {
      material.color.setRGB(...COLLISION_COLOR, THREE.SRGBColorSpace);
      material.emissive.setRGB(0.35, 0, 0);
    } else {
      material.emissive.setRGB(0, 0, 0);
      if (this.coloring === "colormap") {
        const t = this.bodies.length > 1 ? index / (this.bodies.length - 1) : 0;
        material.color.setRGB(...colormap(t), THREE.SRGBColorSpace);
      } else {
        material.color.copy(body.fileColor);
      }
    }
  }

  clear(): void {
    for (const body of this.bodies) body.mesh.material.dispose();
    for (const geometry of this.geometries.values()) geometry.dispose();
    this.geometries.clear();
    this.group.clear();
    this.bodies = [];
  }
}
