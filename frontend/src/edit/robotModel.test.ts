import { describe, expect, it } from "vitest";
import {
  addJoint,
  addLink,
  byuText,
  defaultPrimitive,
  folderOf,
  newRobot,
  primitiveFileNames,
  primitiveGeometry,
  primitiveMesh,
  relativePath,
  removeJoint,
  removeLink,
  toMultiBody,
  validateRobot,
  withJointKind,
  withSize,
  type JointDraft,
  type LinkShape,
  type MeshGeometry,
  type Primitive,
  type RobotDraft,
} from "./robotModel";

const box = (width: number, depth = 0.2, height = 0.2): LinkShape => ({
  kind: "primitive",
  primitive: { shape: "box", width, depth, height },
});
const mesh = (path: string): LinkShape => ({ kind: "mesh", path });
const indexNames = (_: unknown, i: number) => `link${i}.g`;

/** The base with `count` box links in a chain. */
function chain(count: number): RobotDraft {
  let draft = newRobot();
  for (let i = 0; i < count; i++) draft = addLink(draft, box(1));
  return draft;
}

const editJoint = (draft: RobotDraft, j: number, patch: Partial<JointDraft>): RobotDraft => ({
  ...draft,
  joints: draft.joints.map((joint, k) => (k === j ? { ...joint, ...patch } : joint)),
});

describe("editing the draft", () => {
  it("hangs each new link on the last one, its frames at the boxes' ends", () => {
    const draft = chain(2);
    expect(draft.links).toHaveLength(3);
    const ids = draft.links.map((l) => l.id);
    expect(draft.joints.map((j) => [j.parent, j.child])).toEqual([
      [ids[0], ids[1]],
      [ids[1], ids[2]],
    ]);
    expect(draft.joints[0]!.toDh.position).toEqual([0.3, 0, 0]);
    expect(draft.joints[0]!.toChild.position).toEqual([0.5, 0, 0]);
    expect(draft.joints[1]!.toDh.position).toEqual([0.5, 0, 0]);
    expect(new Set(draft.joints.map((j) => j.id)).size).toBe(2);
    expect(validateRobot(draft)).toEqual([]);
  });

  it("removes a link with the joints naming it", () => {
    const draft = removeLink(chain(2), chain(2).links[1]!.id);
    expect(draft.links).toHaveLength(2);
    expect(draft.joints).toEqual([]);
    expect(validateRobot(draft)).toEqual(["Link 1 hangs on no joint."]);
  });

  it("adds a joint to a link that hangs on none", () => {
    const start = chain(2);
    const draft = addJoint(removeJoint(start, start.joints[1]!.id));
    expect(draft.joints.map((j) => [j.parent, j.child])).toEqual([
      [start.links[0]!.id, start.links[1]!.id],
      [start.links[1]!.id, start.links[2]!.id],
    ]);
    expect(addJoint(newRobot())).toEqual(newRobot());
  });

  it("resets the limits when the kind changes", () => {
    const joint = chain(1).joints[0]!;
    expect(withJointKind(joint, "spherical").limits).toEqual([
      [-180, 180],
      [-180, 180],
    ]);
    expect(withJointKind(joint, "prismatic").limits).toEqual([[0, 1]]);
    expect(withJointKind(joint, "nonactuated").limits).toEqual([]);
  });

  it("changes one size of a primitive", () => {
    expect(withSize(defaultPrimitive("cylinder"), "height", 2)).toEqual({
      shape: "cylinder",
      radius: 0.1,
      height: 2,
    });
  });
});

describe("validateRobot", () => {
  it("needs a link", () => {
    expect(validateRobot({ ...newRobot(), links: [] })).toEqual([
      "A robot needs at least one link.",
    ]);
  });

  it("needs positive sizes, a color and a mesh file without spaces", () => {
    let draft = addLink(newRobot(), box(0, -1));
    draft = addLink(draft, mesh(""));
    draft = addLink(draft, mesh("my meshes/arm.g"));
    draft = addLink(draft, { kind: "primitive", primitive: { shape: "sphere", radius: NaN } });
    draft = addLink(draft, box(1), "red");
    expect(validateRobot(draft)).toEqual([
      "Link 1: the box's width must be a positive number.",
      "Link 1: the box's depth must be a positive number.",
      "Link 2: choose a mesh file.",
      "Link 3: the environment file cannot name a mesh with spaces in its path.",
      "Link 4: the sphere's radius must be a positive number.",
      "Link 5: the color must be #rrggbb.",
    ]);
  });

  it("needs limits low <= high and every number set", () => {
    let draft = editJoint(chain(1), 0, { limits: [[10, -10]] });
    expect(validateRobot(draft)).toEqual(["Joint 0: the limit's low end is above its high end."]);
    draft = editJoint(withKind(chain(1), "spherical"), 0, {
      limits: [
        [0, 1],
        [NaN, 1],
      ],
      dh: { alpha: 0, a: NaN, d: 0, theta: 0 },
      toChild: { position: [0, 0, 0], rotation: [0, NaN, 0] },
    });
    expect(validateRobot(draft)).toEqual([
      "Joint 0: the alpha limit needs both ends.",
      "Joint 0: every DH parameter must be set.",
      "Joint 0's transform to the child: every value must be set.",
    ]);
    draft = editJoint(chain(1), 0, { kind: "spherical" });
    expect(validateRobot(draft)).toEqual(["Joint 0: a spherical joint has 2 limits."]);
  });

  it("needs a tree under the base", () => {
    const start = chain(3);
    const [l0, l1, l2, l3] = start.links.map((l) => l.id);
    const twice = { ...start, joints: [...start.joints, { ...start.joints[2]!, id: 99 }] };
    expect(validateRobot(twice)).toEqual(["Link 3 is the child of joints 2, 3: one joint only."]);
    const base = editJoint(start, 0, { parent: l1!, child: l0! });
    expect(validateRobot(base)).toEqual([
      "Joint 0: link 0 is the base, not a joint's child.",
      "Link 1 hangs on no joint.",
    ]);
    const self = editJoint(start, 1, { parent: l2! });
    expect(validateRobot(self)).toEqual([
      "Joint 1 joins link 2 to itself.",
      "Link 2 hangs on no joint.",
    ]);
    // 1 hangs on 3, 3 on 2, 2 on 1: a loop that never reaches the base
    const loop = editJoint(start, 0, { parent: l3!, child: l1! });
    expect(validateRobot(loop)).toEqual(["Links 1, 2, 3 form a loop: they never reach the base."]);
    const gone = editJoint(start, 0, { parent: 1234 });
    expect(validateRobot(gone)).toContain("Joint 0 names a link that does not exist.");
  });

  it("needs a fixed base's placement", () => {
    const draft = { ...newRobot(), base: { ...newRobot().base } };
    draft.base.pose = { position: [NaN, 0, 0], rotation: [0, 0, 0] };
    expect(validateRobot(draft)).toEqual(["The base's placement: every value must be set."]);
    expect(validateRobot({ ...draft, base: { ...draft.base, type: "planar" } })).toEqual([]);
  });
});

function withKind(draft: RobotDraft, kind: JointDraft["kind"]): RobotDraft {
  return { ...draft, joints: draft.joints.map((j) => withJointKind(j, kind)) };
}

const DEG = Math.PI / 180;

describe("toMultiBody", () => {
  it("builds a 2-link revolute arm on a fixed base", () => {
    let draft = chain(2);
    draft = {
      ...draft,
      base: { ...draft.base, pose: { position: [1, 2, 0], rotation: [0, 0, 90] } },
    };
    draft = editJoint(draft, 0, {
      limits: [[-90, 45]],
      dh: { alpha: 90, a: 0, d: 0.1, theta: 30 },
    });
    draft = {
      ...draft,
      links: draft.links.map((l, i) => (i === 2 ? { ...l, color: "#ff8000" } : l)),
    };
    const identity = { position: [0, 0, 0], rotation: [0, 0, 0] };
    expect(toMultiBody(draft, indexNames)).toEqual({
      kind: "active",
      bodies: [
        {
          mesh: "link0.g",
          color: [77 / 255, 77 / 255, 89 / 255, 1],
          recenter: "com",
          base_type: "fixed",
          base_motion: null,
          transform: { position: [1, 2, 0], rotation: [0, 0, 90 * DEG] },
        },
        {
          mesh: "link1.g",
          color: [26 / 255, 153 / 255, 230 / 255, 1],
          recenter: "com",
          base_type: "joint",
          base_motion: null,
          transform: identity,
        },
        {
          mesh: "link2.g",
          color: [1, 128 / 255, 0, 1],
          recenter: "com",
          base_type: "joint",
          base_motion: null,
          transform: identity,
        },
      ],
      joints: [
        {
          parent: 0,
          child: 1,
          kind: "revolute",
          limits: [[-90 * DEG, 45 * DEG]],
          to_dh: { position: [0.3, 0, 0], rotation: [0, 0, 0] },
          dh: { alpha: 90 * DEG, a: 0, d: 0.1, theta: 30 * DEG },
          to_child: { position: [0.5, 0, 0], rotation: [0, 0, 0] },
        },
        {
          parent: 1,
          child: 2,
          kind: "revolute",
          limits: [[-Math.PI, Math.PI]],
          to_dh: { position: [0.5, 0, 0], rotation: [0, 0, 0] },
          dh: { alpha: 0, a: 0, d: 0, theta: 0 },
          to_child: { position: [0.5, 0, 0], rotation: [0, 0, 0] },
        },
      ],
      adjacencies: [],
      label: null,
      moving: false,
    });
  });

  it("builds a planar base robot at the origin, whatever pose the draft kept", () => {
    let draft = addLink(newRobot(), mesh("meshes/arm.g"));
    draft = {
      ...draft,
      base: {
        type: "planar",
        motion: "translational",
        pose: { position: [5, 5, 5], rotation: [1, 2, 3] },
      },
    };
    const multibody = toMultiBody(draft, (link) => (link.shape.kind === "mesh" ? "arm.g" : "b.g"));
    expect(multibody.bodies.map((b) => [b.mesh, b.base_type, b.base_motion])).toEqual([
      ["b.g", "planar", "translational"],
      ["arm.g", "joint", null],
    ]);
    expect(multibody.bodies[0]!.transform).toEqual({ position: [0, 0, 0], rotation: [0, 0, 0] });
    const rotational = toMultiBody(
      { ...draft, base: { ...draft.base, motion: "rotational" } },
      () => "m.g",
    );
    expect(rotational.bodies[0]!.base_motion).toBe("rotational");
  });

  it("converts degrees to radians, and leaves lengths alone", () => {
    let draft = editJoint(chain(2), 0, {
      toDh: { position: [1, 2, 3], rotation: [90, -45, 180] },
      dh: { alpha: -90, a: 0.5, d: 0.25, theta: 360 },
    });
    draft = editJoint(withKind(draft, "spherical"), 0, {
      limits: [
        [-30, 60],
        [0, 90],
      ],
    });
    draft = editJoint(draft, 1, { kind: "prismatic", limits: [[-0.5, 2]] });
    const [spherical, prismatic] = toMultiBody(draft, () => "m.g").joints!;
    expect(spherical!.limits).toEqual([
      [-Math.PI / 6, Math.PI / 3],
      [0, Math.PI / 2],
    ]);
    expect(spherical!.to_dh).toEqual({
      position: [1, 2, 3],
      rotation: [Math.PI / 2, -Math.PI / 4, Math.PI],
    });
    expect(spherical!.dh).toEqual({ alpha: -Math.PI / 2, a: 0.5, d: 0.25, theta: 2 * Math.PI });
    expect(prismatic!.limits).toEqual([[-0.5, 2]]);
  });

  it("refuses a draft with problems", () => {
    expect(() => toMultiBody({ ...newRobot(), links: [] }, () => "m.g")).toThrow(
      "A robot needs at least one link.",
    );
  });
});

/** Parses BYU text the way vizmo.formats.byu does (one part, triangles). */
function parseByu(text: string): MeshGeometry & { header: number[]; parts: number[] } {
  const words = text.split(/\s+/).filter(Boolean).map(Number);
  const [, nverts, npolys] = words;
  const vertices = words.slice(6, 6 + 3 * nverts!);
  const polygons = words.slice(6 + 3 * nverts!);
  expect(polygons).toHaveLength(3 * npolys!);
  polygons.forEach((v, i) => expect(v < 0).toBe(i % 3 === 2));
  return {
    header: words.slice(0, 4),
    parts: words.slice(4, 6),
    vertices,
    triangles: polygons.map((v) => Math.abs(v) - 1),
  };
}

/** Each directed edge once and its reverse once (closed, consistently wound), and the volume
 * by the divergence theorem (positive: wound outward). */
function surface(mesh: MeshGeometry): { closed: boolean; volume: number } {
  const edges = new Map<string, number>();
  let volume = 0;
  const v = (i: number) => mesh.vertices.slice(3 * i, 3 * i + 3) as [number, number, number];
  for (let t = 0; t < mesh.triangles.length; t += 3) {
    const [a, b, c] = mesh.triangles.slice(t, t + 3) as [number, number, number];
    for (const [p, q] of [
      [a, b],
      [b, c],
      [c, a],
    ])
      edges.set(`${p},${q}`, (edges.get(`${p},${q}`) ?? 0) + 1);
    const [p, q, r] = [v(a), v(b), v(c)];
    volume +=
      (p[0] * (q[1] * r[2] - q[2] * r[1]) -
        p[1] * (q[0] * r[2] - q[2] * r[0]) +
        p[2] * (q[0] * r[1] - q[1] * r[0])) /
      6;
  }
  const closed = [...edges].every(([key, count]) => {
    const [p, q] = key.split(",");
    return count === 1 && edges.get(`${q},${p}`) === 1;
  });
  return { closed, volume };
}

describe("primitive meshes", () => {
  const cases: [Primitive, number, number, number][] = [
    [{ shape: "box", width: 1, depth: 0.2, height: 0.3 }, 8, 12, 0.06],
    // 24 segments: the polygon's area is 12 sin(15°) r²
    [{ shape: "cylinder", radius: 0.1, height: 1 }, 50, 96, 12 * Math.sin(Math.PI / 12) * 0.01],
    [{ shape: "sphere", radius: 0.2 }, 266, 528, 0],
  ];

  it.each(cases)("writes a closed outward surface: %o", (primitive, nverts, ntris, volume) => {
    const text = primitiveMesh(primitive);
    const parsed = parseByu(text);
    expect(parsed.header).toEqual([1, nverts, ntris, 3 * ntris]);
    expect(parsed.parts).toEqual([1, ntris]);
    expect(parsed.vertices).toEqual(primitiveGeometry(primitive).vertices);
    expect(parsed.triangles).toEqual(primitiveGeometry(primitive).triangles);
    const { closed, volume: found } = surface(parsed);
    expect(closed).toBe(true);
    expect(nverts - (3 * ntris) / 2 + ntris).toBe(2); // Euler characteristic of a sphere
    if (volume > 0) expect(found).toBeCloseTo(volume, 12);
    else expect(found).toBeGreaterThan(0.95 * (4 / 3) * Math.PI * 0.2 ** 3);
  });

  it("centres the primitives on the origin", () => {
    for (const shape of ["box", "cylinder", "sphere"] as const) {
      const { vertices } = primitiveGeometry(defaultPrimitive(shape));
      const n = vertices.length / 3;
      for (let axis = 0; axis < 3; axis++) {
        const sum = vertices.filter((_, i) => i % 3 === axis).reduce((s, x) => s + x, 0);
        expect(sum / n).toBeCloseTo(0, 12);
      }
    }
  });

  it("writes the text line by line", () => {
    expect(byuText({ vertices: [0, 0, 0, 1, 0, 0, 0, 1.5, 0], triangles: [0, 1, 2] })).toBe(
      "1 3 1 3\n1 1\n0 0 0\n1 0 0\n0 1.5 0\n1 2 -3\n",
    );
  });
});

describe("file names", () => {
  it("finds a mesh relative to the environment's folder", () => {
    expect(folderOf("robots/arm/arm.env")).toBe("robots/arm");
    expect(folderOf("arm.env")).toBe("");
    expect(relativePath("robots/arm", "robots/arm/link.g")).toBe("link.g");
    expect(relativePath("robots/arm", "robots/meshes/link.g")).toBe("../meshes/link.g");
    expect(relativePath("robots/arm", "link.g")).toBe("../../link.g");
    expect(relativePath("", "meshes/link.g")).toBe("meshes/link.g");
    expect(relativePath("a", "a/a")).toBe("a");
  });

  it("names the primitives' files with names not taken yet", () => {
    let draft = addLink(newRobot(), mesh("arm/x.g"));
    draft = addLink(draft, box(1));
    const [base, , second] = draft.links.map((l) => l.id);
    const names = primitiveFileNames(draft, "arm", ["arm/robot-link-0.g", "robot-link-1.g"]);
    expect([...names]).toEqual([
      [base, "arm/robot-link-1.g"],
      [second, "arm/robot-link-2.g"],
    ]);
    expect([...primitiveFileNames(draft, "", ["arm/robot-link-0.g"]).values()]).toEqual([
      "robot-link-0.g",
      "robot-link-1.g",
    ]);
  });
});
