/**
 * The campus navigator (/navigator): from a place to another by the modes and preference
 * chosen. Places are searched by name or alias, or clicked on the map (the first click sets
 * the start, the next the goal); the routes found (up to three alternatives) are drawn on the
 * map and told step by step. Open to anyone when the campus is public; otherwise after login.
 */
import {
  Alert,
  Anchor,
  Card,
  Chip,
  Group,
  List,
  Loader,
  NumberInput,
  SegmentedControl,
  Select,
  Stack,
  Switch,
  Text,
  Title,
} from "@mantine/core";
import { useEffect, useMemo, useState } from "react";
import type { Me } from "@vizmo/shared-schema";
import { errorText } from "../../api/http";
import {
  findRoutes,
  getCampus,
  listCampuses,
  routeImage,
  routeMovie,
  type Campus,
  type CampusSummary,
  type Mode,
  type Place,
  type RouteOut,
  type RoutesRequest,
} from "../../api/navigator";
import { navigate } from "../navigation";
import { CampusMap } from "./CampusMap";
import { MODE_COLORS } from "./campusMap";

/** What the page shows beside the directions: the map, or the server's picture or movie. */
type Shown = "map" | "picture" | "movie";

const MODES: { value: Mode; label: string }[] = [
  { value: "walk", label: "Walk" },
  { value: "bike", label: "Bike" },
  { value: "bus", label: "Bus" },
  { value: "car", label: "Car" },
];
const KIND_LABELS: Record<string, string> = {
  building: "Buildings",
  parking: "Parking",
  bus_stop: "Bus stops",
  landmark: "Landmarks",
};

function placeOptions(campus: Campus) {
  const groups = new Map<string, { value: string; label: string }[]>();
  for (const place of campus.places) {
    const group = KIND_LABELS[place.kind] ?? place.kind;
    const label = place.aliases?.length
      ? `${place.name} (${place.aliases.join(", ")})`
      : place.name;
    groups.set(group, [...(groups.get(group) ?? []), { value: place.id, label }]);
  }
  return [...groups].map(([group, items]) => ({ group, items }));
}

export function NavigatorPage({ campus: asked, me }: { campus: string | null; me: Me | null }) {
  const [campuses, setCampuses] = useState<CampusSummary[] | null>(null);
  const [campus, setCampus] = useState<Campus | null>(null);
  const [start, setStart] = useState<string | null>(null);
  const [goal, setGoal] = useState<string | null>(null);
  const [modes, setModes] = useState<Mode[]>(["walk"]);
  const [preference, setPreference] = useState<"fastest" | "shortest">("fastest");
  const [wheelchair, setWheelchair] = useState(false);
  const [alternatives, setAlternatives] = useState(2);
  const [routes, setRoutes] = useState<RouteOut[] | null>(null);
  /** The request the routes answer (their pictures are asked for by it). */
  const [answered, setAnswered] = useState<RoutesRequest | null>(null);
  const [chosen, setChosen] = useState(0);
  const [error, setError] = useState<string | null>(null);
  const [shown, setShown] = useState<Shown>("map");
  /** The object URL of the chosen route's picture or movie, while one is shown. */
  const [drawing, setDrawing] = useState<string | null>(null);

  useEffect(() => {
    listCampuses().then(setCampuses, (e: unknown) => setError(errorText(e)));
  }, []);
  const name = asked ?? campuses?.[0]?.name ?? null;
  useEffect(() => {
    // Another campus: nothing of the one before carries over.
    setCampus(null);
    setStart(null);
    setGoal(null);
    setRoutes(null);
    setError(null);
    if (name === null) return;
    const abort = new AbortController();
    getCampus(name, abort.signal).then(
      (found) => !abort.signal.aborted && setCampus(found),
      (e: unknown) => !abort.signal.aborted && setError(errorText(e)),
    );
    return () => abort.abort();
  }, [name]);

  const places = useMemo(() => new Map(campus?.places.map((p) => [p.id, p])), [campus]);
  const options = useMemo(() => (campus === null ? [] : placeOptions(campus)), [campus]);
  useEffect(() => {
    if (campus === null || start === null || goal === null || modes.length === 0) {
      setRoutes(null);
      return;
    }
    let current = true;
    setError(null);
    const request = {
      campus: campus.name,
      start,
      goal,
      modes,
      preference,
      alternatives,
      wheelchair,
    };
    findRoutes(request)
      .then((found) => {
        if (!current) return;
        setRoutes(found.routes);
        setAnswered(request);
        setChosen(0);
      })
      .catch((e: unknown) => {
        if (!current) return;
        setRoutes(null);
        setError(errorText(e));
      });
    return () => {
      current = false;
    };
  }, [campus, start, goal, modes.join(","), preference, alternatives, wheelchair]);

  // The chosen route drawn by the server's renderer, while its picture or movie is shown.
  useEffect(() => {
    setDrawing(null);
    if (shown === "map" || answered === null || !routes?.[chosen]) return;
    let url: string | null = null;
    let current = true;
    const asked = { ...answered, route: chosen };
    const drawn =
      shown === "picture"
        ? routeImage({ ...asked, width: 1280, height: 800, camera: "top" })
        : routeMovie({
            ...asked,
            width: 960,
            height: 540,
            format: "mp4",
            fps: 25,
            seconds: null,
            camera: "follow",
            antialias: false,
          });
    drawn
      .then((blob) => {
        if (!current) return;
        url = URL.createObjectURL(blob);
        setDrawing(url);
      })
      .catch((e: unknown) => current && setError(errorText(e)));
    return () => {
      current = false;
      if (url !== null) URL.revokeObjectURL(url);
    };
  }, [shown, routes, answered, chosen]);

  const pick = (place: Place) => {
    if (start === null || goal !== null) {
      setStart(place.id);
      setGoal(null);
    } else setGoal(place.id);
  };

  if (campuses !== null && campuses.length === 0)
    return (
      <Stack p="lg">
        <Title order={2}>Campus navigator</Title>
        {me === null ? (
          <Text>
            No campus is open to everyone.{" "}
            <Anchor href={`/login?next=${encodeURIComponent("/navigator")}`}>Log in</Anchor>
          </Text>
        ) : (
          <Text>There is no campus yet.</Text>
        )}
      </Stack>
    );
  const route = routes?.[chosen];
  return (
    <Group align="stretch" gap={0} wrap="nowrap" h="100%" data-testid="navigator">
      <Stack w={360} p="md" gap="sm" style={{ overflowY: "auto" }}>
        <Group justify="space-between">
          <Title order={3}>Campus navigator</Title>
          {me !== null && (
            <Anchor size="sm" onClick={() => navigate({ page: "workspaces" })}>
              Workspaces
            </Anchor>
          )}
        </Group>
        {campuses !== null && campuses.length > 1 && (
          <Select
            label="Campus"
            value={name}
            data={campuses.map((c) => c.name)}
            onChange={(v) => v && navigate({ page: "navigator", campus: v })}
          />
        )}
        {campus === null ? (
          <Loader size="sm" />
        ) : (
          <>
            <Select
              label="From"
              description="Search a place, or click the map"
              searchable
              clearable
              data={options}
              value={start}
              onChange={setStart}
            />
            <Select
              label="To"
              description="Search a place, or click the map again"
              searchable
              clearable
              data={options}
              value={goal}
              onChange={setGoal}
            />
            <Chip.Group multiple value={modes} onChange={(v) => setModes(v as Mode[])}>
              <Group gap={6}>
                {MODES.map((m) => (
                  <Chip key={m.value} value={m.value} size="xs">
                    {m.label}
                  </Chip>
                ))}
              </Group>
            </Chip.Group>
            <SegmentedControl
              size="xs"
              value={preference}
              onChange={(v) => setPreference(v as "fastest" | "shortest")}
              data={[
                { value: "fastest", label: "Fastest" },
                { value: "shortest", label: "Shortest" },
              ]}
            />
            <Group justify="space-between">
              <Switch
                size="xs"
                label="Wheelchair (no stairs)"
                checked={wheelchair}
                onChange={(e) => setWheelchair(e.currentTarget.checked)}
              />
              <NumberInput
                size="xs"
                w={110}
                label="Alternatives"
                min={1}
                max={3}
                value={alternatives}
                onChange={(v) => setAlternatives(Math.min(3, Math.max(1, Number(v) || 1)))}
              />
            </Group>
          </>
        )}
        {error && <Alert color="red">{error}</Alert>}
        {routes !== null && routes.length === 0 && (
          <Alert color="yellow">No route by these modes.</Alert>
        )}
        {routes?.map((r, k) => (
          <Card
            key={k}
            withBorder
            padding="xs"
            data-testid="route-card"
            style={{ cursor: "pointer", borderColor: k === chosen ? "#228be6" : undefined }}
            onClick={() => setChosen(k)}
          >
            <Group gap={4}>
              {r.modes.map((m) => (
                <span
                  key={m}
                  style={{ width: 10, height: 10, background: MODE_COLORS[m], borderRadius: 5 }}
                />
              ))}
              <Text size="sm" fw={k === chosen ? 700 : 400}>
                {r.summary}
              </Text>
            </Group>
          </Card>
        ))}
        {route !== undefined && (
          <List size="sm" spacing={2} data-testid="directions">
            {route.directions.map((d, i) => (
              <List.Item key={i}>{d.text}</List.Item>
            ))}
          </List>
        )}
      </Stack>
      <Stack style={{ flex: 1, minWidth: 0 }} gap={0}>
        <SegmentedControl
          size="xs"
          m="xs"
          style={{ alignSelf: "flex-start" }}
          value={shown}
          onChange={(v) => setShown(v as Shown)}
          data={[
            { value: "map", label: "Map" },
            { value: "picture", label: "Picture" },
            { value: "movie", label: "Movie" },
          ]}
        />
        {shown !== "map" && drawing === null && (
          <Text size="sm" p="md">
            {routes === null
              ? "Choose a start and a goal."
              : routes.length === 0
                ? "No route to draw."
                : error === null
                  ? `Drawing the route${shown === "movie" ? "'s movie (some seconds)" : ""}…`
                  : `The ${shown} could not be drawn.`}
          </Text>
        )}
        {shown === "picture" && drawing !== null && (
          <img
            data-testid="route-picture"
            src={drawing}
            alt="the chosen route, drawn in 3D"
            style={{ flex: 1, minHeight: 0, objectFit: "contain" }}
          />
        )}
        {shown === "movie" && drawing !== null && (
          <video
            data-testid="route-movie"
            src={drawing}
            controls
            autoPlay
            muted
            loop
            style={{ flex: 1, minHeight: 0, objectFit: "contain" }}
          />
        )}
        {shown === "map" && campus !== null && (
          <CampusMap
            campus={campus}
            routes={routes ?? []}
            chosen={chosen}
            start={start === null ? null : (places.get(start) ?? null)}
            goal={goal === null ? null : (places.get(goal) ?? null)}
            onPick={pick}
          />
        )}
      </Stack>
    </Group>
  );
}
