/** Text for numbers and configurations in the panels. */

export function formatNumber(value: number, digits = 3): string {
  if (!Number.isFinite(value)) return String(value);
  return Math.abs(value) >= 1e5 || (Math.abs(value) < 1e-3 && value !== 0)
    ? value.toExponential(digits)
    : value.toFixed(digits);
}

export function formatConfiguration(
  values: ArrayLike<number>,
  names: readonly string[] = [],
): string {
  return Array.from(values, (v, i) =>
    names[i] ? `${names[i]}=${formatNumber(v)}` : formatNumber(v),
  ).join(" ");
}

/** Row i of an (N, D) array. */
export function row(values: Float32Array, width: number, i: number): Float32Array {
  return values.subarray(i * width, (i + 1) * width);
}
