/** What live collision found: "clear", or a red badge per colliding pair. */
import { Badge, Group } from "@mantine/core";

export function CollisionBadges({
  pairs,
  testId,
}: {
  pairs: readonly [string, string][];
  testId: string;
}) {
  return (
    <Group gap={4} data-testid={testId}>
      {pairs.length === 0 ? (
        <Badge color="green" size="sm">
          clear
        </Badge>
      ) : (
        pairs.map(([a, b]) => (
          <Badge key={`${a}-${b}`} color="red" size="sm">
            {a} – {b}
          </Badge>
        ))
      )}
    </Group>
  );
}
