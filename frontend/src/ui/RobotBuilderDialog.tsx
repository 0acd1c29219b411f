/**
 * Robot construction (thesis: "build their own articulated objects"): links from workspace
 * meshes or primitives, a base, joints with their kind, limits, DH parameters and constant
 * transforms, checked as they are typed and previewed in 3D. "Add to environment" uploads the
 * primitives' meshes next to the environment file and hands the MultiBody to `onBuilt`.
 */
import {
  Alert,
  Button,
  ColorInput,
  Divider,
  Grid,
  Group,
  List,
  Modal,
  NumberInput,
  Paper,
  ScrollArea,
  SegmentedControl,
  Select,
  SimpleGrid,
  Stack,
  Text,
  Title,
  type NumberInputProps,
} from "@mantine/core";
import { useMemo, useRef, useState } from "react";
import type { MultiBody } from "@vizmo/shared-schema";
import { API, errorText, send } from "../api/http";
import {
  addJoint,
  addLink,
  defaultPrimitive,
  dofNames,
  folderOf,
  isAngular,
  JOINT_KINDS,
  newRobot,
  primitiveFileNames,
  primitiveGeometry,
  primitiveMesh,
  primitiveSizes,
  relativePath,
  removeJoint,
  removeLink,
  toMultiBody,
  validateRobot,
  withJointKind,
  withSize,
  type BaseMotion,
  type BaseType,
  type JointDraft,
  type JointKind,
  type LinkDraft,
  type LinkShape,
  type PoseDraft,
  type PrimitiveShape,
  type RobotDraft,
  type Vec3,
} from "../edit/robotModel";
import { RobotPreview } from "./RobotPreview";

interface Props {
  opened: boolean;
  onClose: () => void;
  workspace: string;
  /** The environment file the robot goes into (a workspace path). */
  envPath: string;
  /** Mesh files of the workspace, paths relative to the workspace. */
  meshes: string[];
  /** Puts the robot into the environment; a rejection is shown in the dialog. */
  onBuilt: (multibody: MultiBody) => Promise<void>;
}

/** Uploads the primitive links' meshes (`paths` by link id, all in `folder`). */
async function uploadPrimitives(
  workspace: string,
  folder: string,
  draft: RobotDraft,
  paths: Map<number, string>,
): Promise<void> {
  const form = new FormData();
  form.append("folder", folder);
  form.append("message", "robot construction");
  for (const link of draft.links) {
    const path = paths.get(link.id);
    if (path === undefined || link.shape.kind !== "primitive") continue;
    const text = primitiveMesh(link.shape.primitive);
    form.append(
      "files",
      new Blob([text], { type: "text/plain" }),
      path.slice(path.lastIndexOf("/") + 1),
    );
  }
  await send("POST", `${API}/workspaces/${encodeURIComponent(workspace)}/files`, { body: form });
}

const numberOf = (value: string | number): number =>
  typeof value === "number" ? value : value.trim() === "" ? NaN : Number(value);

/**
 * A NumberInput over a number that may be NaN (an empty field): it keeps the text as typed
 * ("-", "1.") while that text still says the value, and shows the value once it changes
 * elsewhere.
 */
function NumberField({
  value,
  onValue,
  ...props
}: { value: number; onValue: (value: number) => void } & Omit<
  NumberInputProps,
  "value" | "onChange"
>) {
  const [text, setText] = useState<string | number>(value);
  const shown = Object.is(numberOf(text), value) ? text : Number.isNaN(value) ? "" : value;
  return (
    <NumberInput
      size="xs"
      hideControls
      {...props}
      value={shown}
      onChange={(v) => {
        setText(v);
        onValue(numberOf(v));
      }}
    />
  );
}

function Vec3Fields({
  label,
  names,
  value,
  onChange,
}: {
  label: string;
  names: [string, string, string];
  value: Vec3;
  onChange: (value: Vec3) => void;
}) {
  return (
    <Group gap={4} grow wrap="nowrap">
      {names.map((name, k) => (
        <NumberField
          key={name}
          label={name}
          aria-label={`${label} ${name}`}
          value={value[k]!}
          onValue={(v) => onChange(value.map((old, i) => (i === k ? v : old)) as Vec3)}
        />
      ))}
    </Group>
  );
}

function PoseFields({
  label,
  pose,
  onChange,
}: {
  label: string;
  pose: PoseDraft;
  onChange: (pose: PoseDraft) => void;
}) {
  return (
    <Stack gap={2}>
      <Text size="xs" c="dimmed">
        {label}
      </Text>
      <SimpleGrid cols={2} spacing={6}>
        <Vec3Fields
          label={label}
          names={["x", "y", "z"]}
          value={pose.position}
          onChange={(position) => onChange({ ...pose, position })}
        />
        <Vec3Fields
          label={label}
          names={["rx°", "ry°", "rz°"]}
          value={pose.rotation}
          onChange={(rotation) => onChange({ ...pose, rotation })}
        />
      </SimpleGrid>
    </Stack>
  );
}

const SHAPES = [
  { value: "box", label: "Box" },
  { value: "cylinder", label: "Cylinder (axis z)" },
  { value: "sphere", label: "Sphere" },
  { value: "mesh", label: "Workspace mesh" },
];

const SIZE_LABELS: Record<string, string> = {
  width: "Width (x)",
  depth: "Depth (y)",
  height: "Height (z)",
  radius: "Radius",
};

const linkLabel = (index: number) => (index === 0 ? "Link 0 (base)" : `Link ${index}`);

function LinkEditor({
  link,
  index,
  meshes,
  onChange,
  onRemove,
}: {
  link: LinkDraft;
  index: number;
  meshes: string[];
  onChange: (link: LinkDraft) => void;
  onRemove: () => void;
}) {
  const name = linkLabel(index);
  const shape = link.shape;
  const setShape = (value: string) => {
    if (value === (shape.kind === "mesh" ? "mesh" : shape.primitive.shape)) return;
    const next: LinkShape =
      value === "mesh"
        ? { kind: "mesh", path: "" }
        : { kind: "primitive", primitive: defaultPrimitive(value as PrimitiveShape) };
    onChange({ ...link, shape: next });
  };
  return (
    <Paper withBorder p="xs">
      <Stack gap={4}>
        <CardTitle name={name} onRemove={onRemove} />
        <Group gap={6} grow wrap="nowrap">
          <Select
            size="xs"
            label="Shape"
            aria-label={`${name} shape`}
            data={SHAPES}
            value={shape.kind === "mesh" ? "mesh" : shape.primitive.shape}
            onChange={(v) => v && setShape(v)}
            allowDeselect={false}
          />
          <ColorInput
            size="xs"
            label="Color"
            aria-label={`${name} color`}
            format="hex"
            value={link.color}
            onChange={(color) => onChange({ ...link, color })}
          />
        </Group>
        {shape.kind === "mesh" ? (
          <Select
            size="xs"
            label="Mesh file"
            aria-label={`${name} mesh file`}
            placeholder="choose a mesh of the workspace"
            data={meshes}
            value={shape.path || null}
            onChange={(path) => onChange({ ...link, shape: { kind: "mesh", path: path ?? "" } })}
            searchable
            nothingFoundMessage="no such mesh in the workspace"
          />
        ) : (
          <Group gap={6} grow wrap="nowrap">
            {primitiveSizes(shape.primitive).map(([size, value]) => (
              <NumberField
                key={size}
                label={SIZE_LABELS[size]}
                aria-label={`${name} ${size}`}
                min={0}
                value={value}
                onValue={(v) =>
                  onChange({
                    ...link,
                    shape: { kind: "primitive", primitive: withSize(shape.primitive, size, v) },
                  })
                }
              />
            ))}
          </Group>
        )}
      </Stack>
    </Paper>
  );
}

function BaseEditor({
  draft,
  onChange,
}: {
  draft: RobotDraft;
  onChange: (draft: RobotDraft) => void;
}) {
  const base = draft.base;
  return (
    <Stack gap={4}>
      <Group gap="xs">
        <SegmentedControl
          size="xs"
          aria-label="Base type"
          data={[
            { value: "fixed", label: "Fixed" },
            { value: "planar", label: "Planar" },
            { value: "volumetric", label: "Volumetric" },
          ]}
          value={base.type}
          onChange={(type) => onChange({ ...draft, base: { ...base, type: type as BaseType } })}
        />
        {base.type !== "fixed" && (
          <SegmentedControl
            size="xs"
            aria-label="Base motion"
            data={[
              { value: "translational", label: "Translational" },
              { value: "rotational", label: "Rotational" },
            ]}
            value={base.motion}
            onChange={(motion) =>
              onChange({ ...draft, base: { ...base, motion: motion as BaseMotion } })
            }
          />
        )}
      </Group>
      {base.type === "fixed" ? (
        <PoseFields
          label="Base placement"
          pose={base.pose}
          onChange={(pose) => onChange({ ...draft, base: { ...base, pose } })}
        />
      ) : (
        <Text size="xs" c="dimmed">
          A free base moves by the robot's first DOFs: x y{base.type === "volumetric" ? " z" : ""}
          {base.motion === "rotational" ? (base.type === "planar" ? ", rz" : ", rx ry rz") : ""}.
        </Text>
      )}
    </Stack>
  );
}

const KIND_LABELS: Record<JointKind, string> = {
  revolute: "Revolute",
  prismatic: "Prismatic",
  spherical: "Spherical",
  nonactuated: "Non-actuated (fixed)",
};

function JointEditor({
  joint,
  index,
  links,
  onChange,
  onRemove,
}: {
  joint: JointDraft;
  index: number;
  links: LinkDraft[];
  onChange: (joint: JointDraft) => void;
  onRemove: () => void;
}) {
  const name = `Joint ${index}`;
  const linkData = links.map((l, i) => ({ value: String(l.id), label: linkLabel(i) }));
  const dofs = dofNames(joint.kind);
  const unit = isAngular(joint.kind) ? " (°)" : "";
  const setLimit = (k: number, end: 0 | 1, value: number) =>
    onChange({
      ...joint,
      limits: joint.limits.map((limit, i) =>
        i === k ? (limit.map((old, e) => (e === end ? value : old)) as [number, number]) : limit,
      ),
    });
  const dh = joint.dh;
  const dhField = (key: keyof typeof dh, label: string) => (
    <NumberField
      label={label}
      aria-label={`${name} DH ${key}`}
      value={dh[key]}
      onValue={(v) => onChange({ ...joint, dh: { ...dh, [key]: v } })}
    />
  );
  return (
    <Paper withBorder p="xs">
      <Stack gap={4}>
        <CardTitle name={name} onRemove={onRemove} />
        <Group gap={6} grow wrap="nowrap">
          <Select
            size="xs"
            label="Kind"
            aria-label={`${name} kind`}
            data={JOINT_KINDS.map((k) => ({ value: k, label: KIND_LABELS[k] }))}
            value={joint.kind}
            onChange={(kind) => kind && onChange(withJointKind(joint, kind as JointKind))}
            allowDeselect={false}
          />
          {(["parent", "child"] as const).map((end) => (
            <Select
              key={end}
              size="xs"
              label={end === "parent" ? "Parent" : "Child"}
              aria-label={`${name} ${end}`}
              data={linkData}
              value={String(joint[end])}
              onChange={(v) => v && onChange({ ...joint, [end]: Number(v) })}
              allowDeselect={false}
            />
          ))}
        </Group>
        {dofs.map((dof, k) => (
          <Group key={dof} gap={6} grow wrap="nowrap">
            {(["low", "high"] as const).map((end, e) => (
              <NumberField
                key={end}
                label={`${dofs.length > 1 ? `${dof} ${end}` : end === "low" ? "Low" : "High"} limit${unit}`}
                aria-label={`${name} ${dofs.length > 1 ? `${dof} ` : ""}${end} limit`}
                value={joint.limits[k]![e]!}
                onValue={(v) => setLimit(k, e as 0 | 1, v)}
              />
            ))}
          </Group>
        ))}
        <Group gap={6} grow wrap="nowrap">
          {dhField("alpha", "α°")}
          {dhField("a", "a")}
          {dhField("d", "d")}
          {dhField("theta", "θ°")}
        </Group>
        <Text size="xs" c="dimmed">
          {dofs.length === 0
            ? "No DOF: the child stays where the DH parameters put it."
            : `The joint's value${dofs.length > 1 ? "s replace" : " replaces"} ${dofs.join(" and ")}; ` +
              "the DH parameters give the rest pose."}
        </Text>
        <PoseFields
          label={`${name} to DH frame`}
          pose={joint.toDh}
          onChange={(toDh) => onChange({ ...joint, toDh })}
        />
        <PoseFields
          label={`${name} to child frame`}
          pose={joint.toChild}
          onChange={(toChild) => onChange({ ...joint, toChild })}
        />
      </Stack>
    </Paper>
  );
}

export function RobotBuilderDialog({
  opened,
  onClose,
  workspace,
  envPath,
  meshes,
  onBuilt,
}: Props) {
  const [draft, setDraft] = useState<RobotDraft>(newRobot);
  const [busy, setBusy] = useState(false);
  const [error, setError] = useState<string | null>(null);
  /** Mesh files this dialog uploaded: taken even before `meshes` lists them. */
  const uploaded = useRef(new Set<string>());
  const problems = useMemo(() => validateRobot(draft), [draft]);
  const preview = useMemo(
    () => (problems.length === 0 ? toMultiBody(draft, (link) => String(link.id)) : null),
    [draft, problems],
  );
  const geometry = useMemo(
    () =>
      draft.links.map((l) =>
        l.shape.kind === "primitive" ? primitiveGeometry(l.shape.primitive) : null,
      ),
    [draft.links],
  );

  const setLink = (link: LinkDraft) =>
    setDraft((d) => ({ ...d, links: d.links.map((l) => (l.id === link.id ? link : l)) }));
  const setJoint = (joint: JointDraft) =>
    setDraft((d) => ({ ...d, joints: d.joints.map((j) => (j.id === joint.id ? joint : j)) }));

  const build = async () => {
    setBusy(true);
    setError(null);
    try {
      const folder = folderOf(envPath);
      const paths = primitiveFileNames(draft, folder, [...meshes, ...uploaded.current]);
      if (paths.size > 0) {
        await uploadPrimitives(workspace, folder, draft, paths);
        for (const path of paths.values()) uploaded.current.add(path);
      }
      const multibody = toMultiBody(draft, (link) =>
        relativePath(folder, link.shape.kind === "mesh" ? link.shape.path : paths.get(link.id)!),
      );
      await onBuilt(multibody);
      setDraft(newRobot());
    } catch (e) {
      setError(errorText(e));
    } finally {
      setBusy(false);
    }
  };

  return (
    <Modal
      opened={opened}
      onClose={onClose}
      title="Build a robot"
      size="xl"
      attributes={{ content: { "data-testid": "robot-builder" } }}
    >
      <Grid gap="sm">
        <Grid.Col span={7}>
          <ScrollArea.Autosize mah="70vh" offsetScrollbars>
            <Stack gap="xs">
              <Title order={6}>Base</Title>
              <BaseEditor draft={draft} onChange={setDraft} />
              <Divider />
              <Title order={6}>Links</Title>
              {draft.links.map((link, i) => (
                <LinkEditor
                  key={link.id}
                  link={link}
                  index={i}
                  meshes={meshes}
                  onChange={setLink}
                  onRemove={() => setDraft((d) => removeLink(d, link.id))}
                />
              ))}
              <Group gap="xs">
                <Button
                  size="xs"
                  variant="default"
                  onClick={() =>
                    setDraft((d) =>
                      addLink(d, { kind: "primitive", primitive: defaultPrimitive("box") }),
                    )
                  }
                >
                  Add a link
                </Button>
              </Group>
              <Divider />
              <Title order={6}>Joints</Title>
              {draft.joints.length === 0 && (
                <Text size="xs" c="dimmed">
                  No joints: a rigid robot.
                </Text>
              )}
              {draft.joints.map((joint, j) => (
                <JointEditor
                  key={joint.id}
                  joint={joint}
                  index={j}
                  links={draft.links}
                  onChange={setJoint}
                  onRemove={() => setDraft((d) => removeJoint(d, joint.id))}
                />
              ))}
              <Group gap="xs">
                <Button
                  size="xs"
                  variant="default"
                  disabled={draft.links.length < 2}
                  onClick={() => setDraft(addJoint)}
                >
                  Add a joint
                </Button>
              </Group>
            </Stack>
          </ScrollArea.Autosize>
        </Grid.Col>
        <Grid.Col span={5}>
          <Stack gap="xs">
            <RobotPreview multibody={preview} geometry={geometry} />
            {problems.length > 0 ? (
              <Alert color="yellow" title="To fix before adding" p="xs">
                <List size="xs" data-testid="robot-builder-problems">
                  {problems.map((p, i) => (
                    <List.Item key={i}>{p}</List.Item>
                  ))}
                </List>
              </Alert>
            ) : (
              <Text size="xs" c="dimmed">
                {draft.links.length} link{draft.links.length === 1 ? "" : "s"},{" "}
                {draft.joints.length} joint{draft.joints.length === 1 ? "" : "s"}; primitives are
                saved as new .g files next to {envPath}.
              </Text>
            )}
            {error && <Alert color="red">{error}</Alert>}
            <Group justify="flex-end" gap="xs">
              <Button variant="default" onClick={onClose}>
                Close
              </Button>
              <Button
                data-testid="robot-builder-add"
                disabled={problems.length > 0}
                loading={busy}
                onClick={() => void build()}
              >
                Add to environment
              </Button>
            </Group>
          </Stack>
        </Grid.Col>
      </Grid>
    </Modal>
  );
}

/** A link's or joint's card title, with the button that removes it. */
function CardTitle({ name, onRemove }: { name: string; onRemove: () => void }) {
  return (
    <Group justify="space-between" wrap="nowrap">
      <Text size="sm" fw={500}>
        {name}
      </Text>
      <Button size="compact-xs" variant="subtle" color="red" onClick={onRemove}>
        Remove
      </Button>
    </Group>
  );
}
