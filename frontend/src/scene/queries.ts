/** Queries: the robot drawn at each waypoint (start, waypoints, goal) in its role's color,
 * labelled S, W1, W2, ..., G (prefixed by the query number when there are several). */
import * as THREE from "three";
import { CSS2DObject } from "three/addons/renderers/CSS2DRenderer.js";

export type WaypointRole = "start" | "waypoint" | "goal";

export interface WaypointMarker {
  query: number;
  robot: number;
  /** Position in the query's sequence: 0 = start, last = goal. */
  index: number;
  count: number;
  /** Scene body index -> its 16-number column-major matrix at this waypoint. */
  bodies: ReadonlyMap<number, ArrayLike<number>>;
}

export function waypointRole(index: number, count: number): WaypointRole {
  if (index === 0) return "start";
  return index === count - 1 ? "goal" : "waypoint";
}

export function waypointLabel(
  query: number,
  index: number,
  count: number,
  queries: number,
): string {
  const role = waypointRole(index, count);
  const name = role === "start" ? "S" : role === "goal" ? "G" : `W${index}`;
  return queries > 1 ? `Q${query + 1}:${name}` : name;
}

export type QueryColors = Record<WaypointRole, THREE.ColorRepresentation>;

export class QueriesLayer {
  readonly group = new THREE.Group();
  private markers: WaypointMarker[] = [];
  private queryCount = 0;
  labelCount = 0;

  constructor() {
    this.group.name = "queries";
  }

  load(markers: WaypointMarker[], queryCount: number): void {
    this.markers = markers;
    this.queryCount = queryCount;
  }

  /** (Re)draws the markers; `geometryOf(body)` gives a scene body's geometry. */
  draw(
    colors: QueryColors,
    showLabels: boolean,
    geometryOf: (body: number) => THREE.BufferGeometry | null,
  ): void {
    this.dispose();
    const matrix = new THREE.Matrix4();
    for (const marker of this.markers) {
      const role = waypointRole(marker.index, marker.count);
      const material = new THREE.MeshLambertMaterial({
        color: colors[role],
        transparent: true,
        opacity: 0.55,
        depthWrite: false,
      });
      const box = new THREE.Box3();
      for (const [body, values] of marker.bodies) {
        const geometry = geometryOf(body);
        if (geometry === null) continue;
        const mesh = new THREE.Mesh(geometry, material);
        matrix.fromArray(values);
        matrix.decompose(mesh.position, mesh.quaternion, mesh.scale);
        mesh.name = `query ${marker.query} waypoint ${marker.index} body ${body}`;
        mesh.updateMatrixWorld();
        this.group.add(mesh);
        if (geometry.boundingBox === null) geometry.computeBoundingBox();
        box.union(geometry.boundingBox!.clone().applyMatrix4(mesh.matrixWorld));
      }
      if (showLabels && !box.isEmpty()) {
        const element = document.createElement("div");
        element.className = `vizmo-label vizmo-label-${role}`;
        element.textContent = waypointLabel(
          marker.query,
          marker.index,
          marker.count,
          this.queryCount,
        );
        element.style.color = `#${new THREE.Color(colors[role]).getHexString()}`;
        const label = new CSS2DObject(element);
        box.getCenter(label.position);
        label.position.z = box.max.z;
        this.group.add(label);
        this.labelCount++;
      }
    }
  }

  get markerCount(): number {
    return this.markers.length;
  }

  private dispose(): void {
    const materials = new Set<THREE.Material>();
    this.group.traverse((object) => {
      if (object instanceof THREE.Mesh) materials.add(object.material as THREE.Material);
      if (object instanceof CSS2DObject) object.element.remove();
    });
    materials.forEach((m) => m.dispose());
    this.group.clear();
    this.labelCount = 0;
  }

  clear(): void {
    this.dispose();
    this.markers = [];
  }
}
