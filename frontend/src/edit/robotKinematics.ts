/**
 * Where a multibody's bodies stand with every joint at its stored DH parameters, as the
 * backend's KinematicTree.rest_transforms places them (vizmo.kinematics.forward): bases at
 * their `transform`, each body on a joint at parent · to_dh · DH(alpha, a, d, theta) · to_child
 * (thesis eq. 2.3), DH in Craig's convention (vizmo.kinematics.dh, thesis eq. 2.1).
 */
import * as THREE from "three";
import type { MultiBody, Transform } from "@vizmo/shared-schema";
import { transformMatrix } from "./transforms";

const IDENTITY: Transform = { position: [0, 0, 0], rotation: [0, 0, 0] };
const DH_ZERO = { alpha: 0, a: 0, d: 0, theta: 0 };

/** RotX(alpha) TransX(a) RotZ(theta) TransZ(d): frame i in frame i-1. */
export function dhMatrix(alpha: number, a: number, d: number, theta: number): THREE.Matrix4 {
  const [ca, sa, ct, st] = [Math.cos(alpha), Math.sin(alpha), Math.cos(theta), Math.sin(theta)];
  // prettier-ignore
  return new THREE.Matrix4().set(
    ct, -st, 0, a,
    st * ca, ct * ca, -sa, -sa * d,
    st * sa, ct * sa, ca, ca * d,
    0, 0, 0, 1,
  );
}

/**
 * The world matrix of each body, null for a body no joint hangs from a placed body. A body's
 * tree joint is the first joint (in order) naming it as the child, unless it is a base; other
 * joints close chains and are not followed.
 */
export function restTransforms(multibody: MultiBody): (THREE.Matrix4 | null)[] {
  const out: (THREE.Matrix4 | null)[] = multibody.bodies.map((body) =>
    body.base_type === "joint" ? null : transformMatrix(body.transform ?? IDENTITY),
  );
  const joints = multibody.joints ?? [];
  const tree = new Map<number, number>();
  joints.forEach((joint, j) => {
    if (out[joint.child] === null && !tree.has(joint.child)) tree.set(joint.child, j);
  });
  let pending = [...tree.values()].sort((x, y) => x - y);
  while (pending.length > 0) {
    const ready = pending.filter((j) => out[joints[j]!.parent] != null);
    if (ready.length === 0) break;
    for (const j of ready) {
      const joint = joints[j]!;
      const dh = joint.dh ?? DH_ZERO;
      out[joint.child] = out[joint.parent]!.clone()
        .multiply(transformMatrix(joint.to_dh ?? IDENTITY))
        .multiply(dhMatrix(dh.alpha, dh.a, dh.d, dh.theta))
        .multiply(transformMatrix(joint.to_child ?? IDENTITY));
    }
    pending = pending.filter((j) => !ready.includes(j));
  }
  return out;
}
