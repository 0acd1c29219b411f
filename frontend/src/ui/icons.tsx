/** Small inline SVG icons (no icon font: the fonts of a headless machine lack the media glyphs). */

const PATHS = {
  first: "M5 4h2v16H5zM19 4v16L8 12z",
  back: "M5 4h2v16H5zM9 12l10-8v16z",
  reverse: "M18 4v16L6 12z",
  play: "M6 4v16l12-8z",
  pause: "M6 4h4v16H6zM14 4h4v16h-4z",
  forward: "M17 4h2v16h-2zM15 12L5 20V4z",
  last: "M17 4h2v16h-2zM5 4v16l11-8z",
  info: "M11 7h2v2h-2zM11 11h2v6h-2zM12 2a10 10 0 100 20 10 10 0 000-20zm0 2a8 8 0 110 16 8 8 0 010-16z",
} as const;

export type IconName = keyof typeof PATHS;

export function Icon({ name, size = 16 }: { name: IconName; size?: number }) {
  return (
    <svg width={size} height={size} viewBox="0 0 24 24" fill="currentColor" aria-hidden="true">
      <path d={PATHS[name]} />
    </svg>
  );
}
