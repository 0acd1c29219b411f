/** The camera: orbit/pan/zoom controls, framing a box, preset views, saved views, and a camera
 * mounted on a robot body that follows it during animation. */
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

export type PresetView = "front" | "back" | "left" | "right" | "top" | "bottom" | "iso";

/** Directions from the target to the eye, z up (the environments' convention). */
const PRESET_DIRECTIONS: Record<PresetView, [number, number, number]> = {
  front: [0, -1, 0],
  back: [0, 1, 0],
  left: [-1, 0, 0],
  right: [1, 0, 0],
  top: [0, 0, 1],
  bottom: [0, 0, -1],
  iso: [1, -1, 0.8],
};

export interface CameraState {
  position: [number, number, number];
  target: [number, number, number];
  up: [number, number, number];
  fov: number;
}

/** The vertical field of view, in degrees, of a camera not restored to another. */
export const DEFAULT_FOV = 45;

/** The eye distance at which a sphere of `radius` fills a vertical field of `fov` degrees. */
export function fitDistance(radius: number, fov: number, aspect: number): number {
  const vertical = THREE.MathUtils.degToRad(fov) / 2;
  const horizontal = Math.atan(Math.tan(vertical) * Math.max(aspect, 1e-3));
  return Math.max(radius, 1e-6) / Math.sin(Math.min(vertical, horizontal));
}

export class CameraRig {
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  private home: CameraState | null = null;
  private bounds = new THREE.Box3(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
  /** The camera in the frame of the body it is mounted on, while it follows one. */
  private mount: THREE.Matrix4 | null = null;

  constructor(element: HTMLElement, aspect: number) {
    this.camera = new THREE.PerspectiveCamera(DEFAULT_FOV, aspect, 0.01, 1000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, element);
    this.controls.enableDamping = false;
    this.controls.screenSpacePanning = true;
  }

  setBounds(box: THREE.Box3): void {
    this.bounds.copy(box);
    const size = box.getSize(new THREE.Vector3()).length();
    this.camera.near = Math.max(size / 1000, 1e-4);
    this.camera.far = size * 100 + 10;
    this.camera.updateProjectionMatrix();
    this.preset("iso");
    this.home = this.state();
  }

  /** Looks at the bounds from a preset direction, the whole box in view, with the default
   * field of view (a restored camera may have had another). */
  preset(view: PresetView): void {
    this.camera.fov = DEFAULT_FOV;
    this.camera.updateProjectionMatrix();
    const center = this.bounds.getCenter(new THREE.Vector3());
    const radius = this.bounds.getBoundingSphere(new THREE.Sphere()).radius;
    const direction = new THREE.Vector3(...PRESET_DIRECTIONS[view]).normalize();
    const distance = fitDistance(radius, this.camera.fov, this.camera.aspect) * 1.05;
    this.camera.up.set(
      0,
      view === "top" || view === "bottom" ? 1 : 0,
      view === "top" || view === "bottom" ? 0 : 1,
    );
    this.camera.position.copy(center).addScaledVector(direction, distance);
    this.controls.target.copy(center);
    this.camera.lookAt(center);
    this.controls.update();
  }

  /** Frames the bounds from the current direction. */
  fit(): void {
    const center = this.bounds.getCenter(new THREE.Vector3());
    const radius = this.bounds.getBoundingSphere(new THREE.Sphere()).radius;
    const direction = this.camera.position.clone().sub(this.controls.target).normalize();
    if (direction.lengthSq() === 0) direction.set(1, -1, 0.8).normalize();
    this.controls.target.copy(center);
    this.camera.position
      .copy(center)
      .addScaledVector(direction, fitDistance(radius, this.camera.fov, this.camera.aspect) * 1.05);
    this.controls.update();
  }

  reset(): void {
    if (this.home !== null) this.restore(this.home);
  }

  state(): CameraState {
    return {
      position: this.camera.position.toArray(),
      target: this.controls.target.toArray(),
      up: this.camera.up.toArray(),
      fov: this.camera.fov,
    };
  }

  restore(state: CameraState): void {
    this.camera.position.fromArray(state.position);
    this.controls.target.fromArray(state.target);
    this.camera.up.fromArray(state.up);
    this.camera.fov = state.fov;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  setAspect(aspect: number): void {
    this.camera.aspect = aspect;
    this.camera.updateProjectionMatrix();
  }

  /** Mounts the camera on a body (given its world matrix now): from here on it keeps its
   * place relative to that body, see {@link follow}. */
  mountOn(body: THREE.Matrix4): void {
    this.camera.updateMatrixWorld();
    this.mount = body.clone().invert().multiply(this.camera.matrixWorld);
    this.controls.enabled = false;
  }

  unmount(): void {
    this.mount = null;
    this.controls.enabled = true;
    const forward = new THREE.Vector3(0, 0, -1).applyQuaternion(this.camera.quaternion);
    const distance = this.camera.position.distanceTo(this.controls.target);
    this.controls.target.copy(this.camera.position).addScaledVector(forward, distance);
    this.controls.update();
  }

  get mounted(): boolean {
    return this.mount !== null;
  }

  /** Moves a mounted camera with its body. */
  follow(body: THREE.Matrix4): void {
    if (this.mount === null) return;
    const world = body.clone().multiply(this.mount);
    world.decompose(this.camera.position, this.camera.quaternion, new THREE.Vector3());
    this.camera.updateMatrixWorld();
  }

  dispose(): void {
    this.controls.dispose();
  }
}
