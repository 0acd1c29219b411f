/** Roadmap nodes drawn as the robot standing at them: one InstancedMesh per robot body, one
 * instance per node shown, tinted with the node's component color. Poses come from the
 * backend's kinematics for a sample of the nodes (a robot per node of a 100k-node roadmap
 * would hide everything anyway). */
import * as THREE from "three";

/** At most this many nodes get a robot. */
export const MAX_NODE_ROBOTS = 500;

/** Up to `limit` rows spread evenly over the given ones (all of them when fewer). */
export function sampleRows(rows: ArrayLike<number>, limit = MAX_NODE_ROBOTS): number[] {
  const n = rows.length;
  if (n <= limit) return Array.from(rows);
  return Array.from({ length: limit }, (_, k) => rows[Math.floor((k * n) / limit)]!);
}

export interface NodeRobotPoses {
  /** The roadmap rows posed. */
  rows: number[];
  /** Scene body index -> (rows, 16) column-major matrices. */
  bodies: Map<number, Float32Array>;
}

export class NodeRobots {
  readonly group = new THREE.Group();
  private meshes: THREE.InstancedMesh<THREE.BufferGeometry, THREE.MeshLambertMaterial>[] = [];
  count = 0;

  constructor() {
    this.group.name = "roadmap node robots";
  }

  set(
    poses: NodeRobotPoses | null,
    nodeColors: Float32Array | null,
    geometryOf: (body: number) => THREE.BufferGeometry | null,
  ): void {
    this.clear();
    if (poses === null) return;
    const color = new THREE.Color();
    for (const [body, matrices] of poses.bodies) {
      const geometry = geometryOf(body);
      if (geometry === null) continue;
      const mesh = new THREE.InstancedMesh(
        geometry,
        new THREE.MeshLambertMaterial(),
        poses.rows.length,
      );
      mesh.instanceMatrix.array.set(matrices.subarray(0, 16 * poses.rows.length));
      mesh.instanceMatrix.needsUpdate = true;
      poses.rows.forEach((row, k) => {
        if (nodeColors === null) color.setRGB(0.8, 0.8, 0.8);
        else color.setRGB(nodeColors[3 * row]!, nodeColors[3 * row + 1]!, nodeColors[3 * row + 2]!);
        mesh.setColorAt(k, color);
      });
      mesh.frustumCulled = false;
      mesh.name = `node robots, body ${body}`;
      this.meshes.push(mesh);
      this.group.add(mesh);
    }
    this.count = poses.rows.length;
  }

  clear(): void {
    for (const mesh of this.meshes) {
      mesh.material.dispose();
      mesh.dispose();
    }
    this.meshes = [];
    this.group.clear();
    this.count = 0;
  }
}
