/**
 * The transform gizmo: three.js's TransformControls on a proxy object placed where the edited
 * thing is. A drag reports the world motion D it made so far (proxy now · proxy at the start⁻¹);
 * the bodies that follow it are drawn at D·(their pose at the start), and what the motion means
 * (an obstacle's new placement, a robot's new base DOFs) is the UI's to work out.
 */
import * as THREE from "three";
import { TransformControls } from "three/addons/controls/TransformControls.js";

export type GizmoMode = "translate" | "rotate";

const IDENTITY = new THREE.Matrix4();

export interface GizmoTarget {
  /** Where the gizmo stands (the first moved body's pose, say). */
  anchor: THREE.Matrix4;
  /** The meshes moved along, drawn as the drag goes. */
  meshes: THREE.Object3D[];
  mode: GizmoMode;
  /** Axes offered (a planar robot: x, y and the turn about z). */
  axes?: { x: boolean; y: boolean; z: boolean };
  /** While dragging, the motion so far (called on every pointer move). */
  change: (delta: THREE.Matrix4) => void;
  /** The drag ended: its whole motion (one edit, one undo step). */
  commit: (delta: THREE.Matrix4) => void;
}

export class Gizmo {
  readonly controls: TransformControls;
  private readonly proxy = new THREE.Object3D();
  private start = new THREE.Matrix4();
  private starts: THREE.Matrix4[] = [];
  private target: GizmoTarget | null = null;
  /** What was asked for while a drag went on (a reload, a new selection): done after it, so
   * that the drag still ends in its commit. */
  private pending: { target: GizmoTarget | null } | null = null;

  constructor(camera: THREE.Camera, element: HTMLElement, scene: THREE.Scene) {
    this.controls = new TransformControls(camera, element);
    this.controls.setSpace("world");
    this.proxy.name = "gizmo-anchor";
    scene.add(this.proxy, this.controls.getHelper());
    this.controls.addEventListener("mouseDown", () => {
      this.start.copy(this.proxy.matrix);
      this.starts =
        this.target?.meshes.map((m) =>
          new THREE.Matrix4().compose(m.position, m.quaternion, m.scale),
        ) ?? [];
    });
    this.controls.addEventListener("objectChange", () => {
      const delta = this.delta();
      if (delta === null || this.target === null) return;
      this.target.meshes.forEach((mesh, i) => {
        delta
          .clone()
          .multiply(this.starts[i]!)
          .decompose(mesh.position, mesh.quaternion, mesh.scale);
      });
      this.target.change(delta);
    });
    this.controls.addEventListener("mouseUp", () => {
      const delta = this.delta();
      // A click on a handle moves nothing: no edit.
      if (delta !== null && !delta.equals(IDENTITY)) this.target?.commit(delta);
      const pending = this.pending;
      this.pending = null;
      // After the controls have ended the drag (they do once this event returns).
      if (pending !== null)
        queueMicrotask(() => (pending.target ? this.attach(pending.target) : this.detach()));
    });
  }

  get attached(): boolean {
    return this.target !== null;
  }

  /** Where the gizmo stands (world). */
  position(out: THREE.Vector3): THREE.Vector3 {
    return out.copy(this.proxy.position);
  }

  attach(target: GizmoTarget): void {
    if (this.controls.dragging) {
      this.pending = { target };
      return;
    }
    this.target = target;
    target.anchor.decompose(this.proxy.position, this.proxy.quaternion, this.proxy.scale);
    this.proxy.scale.set(1, 1, 1);
    this.proxy.updateMatrix();
    this.controls.setMode(target.mode);
    const axes = target.axes ?? { x: true, y: true, z: true };
    const rotating = target.mode === "rotate";
    // Turning about an axis needs the other two free; a planar robot turns about z only.
    this.controls.showX = rotating ? axes.x && axes.y && axes.z : axes.x;
    this.controls.showY = rotating ? axes.x && axes.y && axes.z : axes.y;
    this.controls.showZ = axes.z || rotating;
    this.controls.attach(this.proxy);
  }

  detach(): void {
    if (this.controls.dragging) {
      this.pending = { target: null };
      return;
    }
    this.target = null;
    this.controls.detach();
  }

  dispose(): void {
    this.detach();
    this.controls.getHelper().removeFromParent();
    this.proxy.removeFromParent();
    this.controls.dispose();
  }

  private delta(): THREE.Matrix4 | null {
    if (this.target === null) return null;
    this.proxy.updateMatrix();
    return this.proxy.matrix.clone().multiply(this.start.clone().invert());
  }
}
