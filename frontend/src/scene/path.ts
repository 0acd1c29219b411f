/** The path: its frames (every scene body's pose per frame, as the backend sends them) and its
 * ghosts, wireframe copies of the moving bodies every k-th frame colored along a gradient,
 * one InstancedMesh per moving body so a thousand ghosts cost one draw call per body. */
import * as THREE from "three";
import type { PathFramesBuffer } from "../api/buffers";
import { gradient, type RGB } from "./colors";

export interface GhostStyle {
  show: boolean;
  every: number;
  /** sRGB colors of the first and the last ghost. */
  from: RGB;
  to: RGB;
}

/** The frames a ghost is drawn at: 0, k, 2k, ... and always the last. */
export function ghostFrames(frameCount: number, every: number): number[] {
  if (frameCount <= 0) return [];
  const step = Math.max(1, Math.floor(every));
  const out: number[] = [];
  for (let t = 0; t < frameCount; t += step) out.push(t);
  if (out[out.length - 1] !== frameCount - 1) out.push(frameCount - 1);
  return out;
}

/** Bodies whose pose changes over the path (the others need no ghosts). */
export function movingBodies(frames: PathFramesBuffer, epsilon = 1e-6): number[] {
  const { frameCount: t, bodyCount: b, poses } = frames;
  const out: number[] = [];
  for (let body = 0; body < b; body++) {
    let moving = false;
    for (let f = 1; f < t && !moving; f++) {
      for (let k = 0; k < 7; k++) {
        if (Math.abs(poses[(f * b + body) * 7 + k]! - poses[body * 7 + k]!) > epsilon) {
          moving = true;
          break;
        }
      }
    }
    if (moving) out.push(body);
  }
  return out;
}

export class PathLayer {
  readonly group = new THREE.Group();
  frames: PathFramesBuffer | null = null;
  moving: number[] = [];
  private ghosts: THREE.InstancedMesh<THREE.BufferGeometry, THREE.MeshBasicMaterial>[] = [];
  ghostCount = 0;

  constructor() {
    this.group.name = "path ghosts";
  }

  load(frames: PathFramesBuffer | null): void {
    this.clear();
    this.frames = frames;
    this.moving = frames === null ? [] : movingBodies(frames);
  }

  get frameCount(): number {
    return this.frames?.frameCount ?? 0;
  }

  /** Offset of frame t's first pose in the frames buffer. */
  offsetOf(frame: number): number {
    const frames = this.frames;
    if (frames === null) return 0;
    const t = Math.min(Math.max(Math.round(frame), 0), frames.frameCount - 1);
    return t * frames.bodyCount * 7;
  }

  /** Rebuilds the ghosts; `geometryOf(body)` gives the geometry of a scene body. */
  setGhosts(style: GhostStyle, geometryOf: (body: number) => THREE.BufferGeometry | null): void {
    this.disposeGhosts();
    const frames = this.frames;
    if (frames === null || !style.show) return;
    const at = ghostFrames(frames.frameCount, style.every);
    this.ghostCount = at.length;
    const color = new THREE.Color();
    const matrix = new THREE.Matrix4();
    const position = new THREE.Vector3();
    const quaternion = new THREE.Quaternion();
    const unit = new THREE.Vector3(1, 1, 1);
    for (const body of this.moving) {
      const geometry = geometryOf(body);
      if (geometry === null) continue;
      const material = new THREE.MeshBasicMaterial({
        wireframe: true,
        transparent: true,
        opacity: 0.5,
      });
      const mesh = new THREE.InstancedMesh(geometry, material, at.length);
      mesh.name = `ghosts of body ${body}`;
      mesh.frustumCulled = false;
      at.forEach((t, k) => {
        const o = (t * frames.bodyCount + body) * 7;
        const p = frames.poses;
        position.set(p[o]!, p[o + 1]!, p[o + 2]!);
        quaternion.set(p[o + 3]!, p[o + 4]!, p[o + 5]!, p[o + 6]!);
        mesh.setMatrixAt(k, matrix.compose(position, quaternion, unit));
        const f = at.length > 1 ? k / (at.length - 1) : 0;
        color.setRGB(...gradient(f, style.from, style.to), THREE.SRGBColorSpace);
        mesh.setColorAt(k, color);
      });
      this.ghosts.push(mesh);
      this.group.add(mesh);
    }
  }

  private disposeGhosts(): void {
    for (const mesh of this.ghosts) {
      mesh.material.dispose();
      mesh.dispose();
    }
    this.ghosts = [];
    this.group.clear();
    this.ghostCount = 0;
  }

  clear(): void {
    this.disposeGhosts();
    this.frames = null;
    this.moving = [];
  }
}
