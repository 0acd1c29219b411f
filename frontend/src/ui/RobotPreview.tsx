/**
 * A small 3D view of the robot being built, every joint at its stored DH parameters: the
 * primitive links solid in their colours, every link's frame as axes (a workspace mesh's link
 * shows only its frame: its geometry is not loaded here), and a line from each joint's parent
 * frame to its child's. Z is up, as in the main view; drawn on demand.
 */
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { useEffect, useRef } from "react";
import type { MultiBody } from "@vizmo/shared-schema";
import { restTransforms } from "../edit/robotKinematics";
import type { MeshGeometry } from "../edit/robotModel";
import { BACKGROUND_COLOR } from "../scene/colors";

interface Props {
  /** The robot, or null while the draft has problems. */
  multibody: MultiBody | null;
  /** Each body's geometry, null for one not drawn (a workspace mesh). */
  geometry: readonly (MeshGeometry | null)[];
}

class PreviewView {
  private readonly renderer = new THREE.WebGLRenderer({ antialias: true });
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(45, 1, 0.01, 1000);
  private readonly controls: OrbitControls;
  private readonly robot = new THREE.Group();
  private readonly observer: ResizeObserver;
  /** The body count the camera was last fitted to: it refits when links come or go. */
  private fittedTo = -1;

  constructor(private readonly host: HTMLElement) {
    this.renderer.setPixelRatio(window.devicePixelRatio);
    host.appendChild(this.renderer.domElement);
    this.scene.background = new THREE.Color().setRGB(...BACKGROUND_COLOR, THREE.SRGBColorSpace);
    this.camera.up.set(0, 0, 1);
    const light = new THREE.DirectionalLight(0xffffff, 2);
    light.position.set(1, 1, 2);
    this.camera.add(light);
    this.scene.add(this.camera, new THREE.HemisphereLight(0xffffff, 0x444444, 1.5), this.robot);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener("change", () => this.render());
    this.observer = new ResizeObserver(() => this.resize());
    this.observer.observe(host);
    this.resize();
  }

  show(multibody: MultiBody | null, geometry: readonly (MeshGeometry | null)[]): void {
    this.clear();
    if (multibody !== null) this.build(multibody, geometry);
    this.render();
  }

  private build(multibody: MultiBody, geometry: readonly (MeshGeometry | null)[]): void {
    const placements = restTransforms(multibody);
    multibody.bodies.forEach((body, i) => {
      const shape = geometry[i];
      const placement = placements[i];
      if (!shape || !placement) return;
      const buffer = new THREE.BufferGeometry();
      buffer.setAttribute("position", new THREE.Float32BufferAttribute(shape.vertices, 3));
      buffer.setIndex(shape.triangles);
      const [r, g, b] = body.color ?? [0.7, 0.7, 0.7, 1];
      const color = new THREE.Color().setRGB(r, g, b, THREE.SRGBColorSpace);
      const mesh = new THREE.Mesh(
        buffer,
        new THREE.MeshStandardMaterial({ color, flatShading: true }),
      );
      mesh.applyMatrix4(placement);
      this.robot.add(mesh);
    });
    const origins = placements.map((m) =>
      m ? new THREE.Vector3().setFromMatrixPosition(m) : null,
    );
    const bounds = new THREE.Box3().setFromObject(this.robot);
    for (const origin of origins) if (origin) bounds.expandByPoint(origin);
    const sphere = bounds.getBoundingSphere(new THREE.Sphere());
    const radius = Math.max(sphere.radius, 0.1);
    placements.forEach((placement) => {
      if (!placement) return;
      const axes = new THREE.AxesHelper(radius * 0.25);
      axes.applyMatrix4(placement);
      this.robot.add(axes);
    });
    const segments = (multibody.joints ?? []).flatMap((joint) => {
      const [from, to] = [origins[joint.parent], origins[joint.child]];
      return from && to ? [from, to] : [];
    });
    if (segments.length > 0) {
      const skeleton = new THREE.BufferGeometry().setFromPoints(segments);
      this.robot.add(
        new THREE.LineSegments(skeleton, new THREE.LineBasicMaterial({ color: 0xffd600 })),
      );
    }
    if (this.fittedTo !== multibody.bodies.length) {
      this.fittedTo = multibody.bodies.length;
      this.fit(sphere.center, radius);
    }
  }

  private fit(center: THREE.Vector3, radius: number): void {
    const distance = (1.3 * radius) / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2));
    const direction = new THREE.Vector3(1, -1.4, 0.9).normalize();
    this.camera.position.copy(center).addScaledVector(direction, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
  }

  private clear(): void {
    this.robot.traverse((object) => {
      if (object instanceof THREE.Mesh || object instanceof THREE.LineSegments) {
        object.geometry.dispose();
        (object.material as THREE.Material).dispose();
      }
    });
    this.robot.clear();
  }

  private resize(): void {
    const { clientWidth: width, clientHeight: height } = this.host;
    if (width === 0 || height === 0) return;
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  private render(): void {
    this.renderer.render(this.scene, this.camera);
  }

  dispose(): void {
    this.observer.disconnect();
    this.controls.dispose();
    this.clear();
    this.renderer.dispose();
    this.renderer.domElement.remove();
  }
}

export function RobotPreview({ multibody, geometry }: Props) {
  const host = useRef<HTMLDivElement | null>(null);
  const view = useRef<PreviewView | null>(null);

  useEffect(() => {
    const created = new PreviewView(host.current!);
    view.current = created;
    return () => {
      created.dispose();
      view.current = null;
    };
  }, []);

  useEffect(() => view.current?.show(multibody, geometry), [multibody, geometry]);

  return (
    <div
      ref={host}
      data-testid="robot-preview"
      aria-label="Preview of the robot"
      style={{ height: 300, borderRadius: 4, overflow: "hidden" }}
    />
  );
}
