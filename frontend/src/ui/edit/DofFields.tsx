/** A configuration as one field per DOF: a number (angles in degrees) and, for a bounded DOF,
 * a slider. `onChange` reports every move (`final` false) and the value settled on (true). */
import { Group, NumberInput, Slider, Stack, Text } from "@mantine/core";
import type { SceneDof } from "@vizmo/shared-schema";

const DEGREES = 180 / Math.PI;

export function shownValue(dof: SceneDof, value: number): number {
  return dof.unit === "radian" ? value * DEGREES : value;
}

export function modelValue(dof: SceneDof, shown: number): number {
  return dof.unit === "radian" ? shown / DEGREES : shown;
}

function bounded(dof: SceneDof): dof is SceneDof & { lower: number; upper: number } {
  return dof.lower !== null && dof.upper !== null && dof.upper > dof.lower;
}

export function DofFields({
  dofs,
  values,
  onChange,
  disabled = false,
  focused = [],
}: {
  dofs: readonly SceneDof[];
  values: readonly number[];
  onChange: (values: number[], final: boolean) => void;
  disabled?: boolean;
  /** DOFs to point out (a picked link's joint), by name. */
  focused?: readonly string[];
}) {
  const put = (i: number, shown: number, final: boolean) => {
    const next = [...values];
    next[i] = modelValue(dofs[i]!, shown);
    onChange(next, final);
  };
  return (
    <Stack gap={4} data-testid="dof-fields">
      {dofs.map((dof, i) => {
        const value = shownValue(dof, values[i] ?? 0);
        const unit = dof.unit === "radian" ? "°" : "";
        return (
          <Stack gap={0} key={dof.name}>
            <Group gap="xs" wrap="nowrap">
              <Text
                size="xs"
                w={56}
                ff="monospace"
                fw={focused.includes(dof.name) ? 700 : 400}
                c={focused.includes(dof.name) ? "yellow" : undefined}
                data-focused={focused.includes(dof.name) || undefined}
              >
                {dof.name}
              </Text>
              <NumberInput
                size="xs"
                aria-label={`DOF ${dof.name}`}
                value={Number(value.toFixed(4))}
                decimalScale={4}
                suffix={unit}
                disabled={disabled}
                min={bounded(dof) ? shownValue(dof, dof.lower) : undefined}
                max={bounded(dof) ? shownValue(dof, dof.upper) : undefined}
                onBlur={(e) => {
                  const typed = Number.parseFloat(e.currentTarget.value);
                  if (Number.isFinite(typed) && typed !== Number(value.toFixed(4)))
                    put(i, typed, true);
                }}
                onKeyDown={(e) => e.key === "Enter" && e.currentTarget.blur()}
                style={{ flex: 1 }}
              />
            </Group>
            {bounded(dof) && (
              <Slider
                size="xs"
                thumbLabel={`slider ${dof.name}`}
                min={shownValue(dof, dof.lower)}
                max={shownValue(dof, dof.upper)}
                step={(shownValue(dof, dof.upper) - shownValue(dof, dof.lower)) / 200}
                value={Math.min(
                  Math.max(value, shownValue(dof, dof.lower)),
                  shownValue(dof, dof.upper),
                )}
                label={(v) => `${v.toFixed(2)}${unit}`}
                disabled={disabled}
                onChange={(v) => put(i, v, false)}
                onChangeEnd={(v) => put(i, v, true)}
                ml={64}
              />
            )}
          </Stack>
        );
      })}
    </Stack>
  );
}
