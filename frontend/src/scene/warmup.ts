/** Shader programs compiled while the scene's data is still on its way. Compiling and
 * linking a program costs a few hundred milliseconds on a software GL (llvmpipe), so the
 * first frame of a big roadmap would otherwise pay for every material it uses at once. The
 * objects here use the material kinds the layers use, on empty geometry: nothing is drawn. */
import * as THREE from "three";

/** Three points at the origin, with the attributes the layers' geometries have: a program
 * differs by which attributes it reads (normals for meshes, colors per vertex). */
function emptyGeometry(attributes: { normal?: boolean; color?: boolean }): THREE.BufferGeometry {
  const geometry = new THREE.BufferGeometry();
  const zeros = () => new THREE.BufferAttribute(new Float32Array(9), 3);
  geometry.setAttribute("position", zeros());
  if (attributes.normal === true) geometry.setAttribute("normal", zeros());
  if (attributes.color === true) geometry.setAttribute("color", zeros());
  return geometry;
}

function instanced(material: THREE.Material): THREE.InstancedMesh {
  const mesh = new THREE.InstancedMesh(emptyGeometry({ normal: true }), material, 1);
  mesh.setColorAt(0, new THREE.Color());
  return mesh;
}

/** One object per material kind of the layers (bodies, node boxes and robots, points, edges,
 * overlays and helpers, path ghosts, query markers). */
export function warmUpObjects(): THREE.Object3D[] {
  return [
    new THREE.Mesh(
      emptyGeometry({ normal: true }),
      new THREE.MeshLambertMaterial({ flatShading: true, side: THREE.DoubleSide }),
    ),
    instanced(new THREE.MeshLambertMaterial()),
    new THREE.Points(
      emptyGeometry({ color: true }),
      new THREE.PointsMaterial({ vertexColors: true, sizeAttenuation: false }),
    ),
    new THREE.Points(emptyGeometry({}), new THREE.PointsMaterial({ sizeAttenuation: false })),
    new THREE.LineSegments(
      emptyGeometry({ color: true }),
      new THREE.LineBasicMaterial({ vertexColors: true }),
    ),
    new THREE.LineSegments(emptyGeometry({}), new THREE.LineBasicMaterial()),
    instanced(new THREE.MeshBasicMaterial({ wireframe: true, transparent: true })),
    new THREE.Mesh(
      emptyGeometry({ normal: true }),
      new THREE.MeshLambertMaterial({ transparent: true, depthWrite: false }),
    ),
  ];
}

/** Compiles the programs of {@link warmUpObjects} for `scene`'s lights. Call the returned
 * function once the scene's own objects have been drawn: disposing the warm-up materials
 * before that would free the programs (three.js counts their users). */
export function warmUp(
  renderer: THREE.WebGLRenderer,
  scene: THREE.Scene,
  camera: THREE.Camera,
): () => void {
  const group = new THREE.Group();
  group.add(...warmUpObjects());
  scene.add(group);
  renderer.compileAsync(scene, camera).finally(() => scene.remove(group));
  return () => {
    scene.remove(group);
    group.traverse((object) => {
      const mesh = object as Partial<THREE.Mesh>;
      mesh.geometry?.dispose();
      (mesh.material as THREE.Material | undefined)?.dispose();
    });
  };
}
