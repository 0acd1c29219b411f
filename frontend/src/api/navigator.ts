/** The navigator's REST calls: campuses, places, routes with directions. */
import type { Schema } from "@vizmo/shared-schema";
import { API, getJson, send, sendJson } from "./http";

export type Campus = Schema<"Campus">;
export type CampusSummary = Schema<"CampusSummary">;
export type Place = Schema<"Place">;
export type Mode = Schema<"Mode">;
export type RoutesRequest = Schema<"RoutesRequest">;
export type RouteOut = Schema<"RouteOut">;
export type RoutesResponse = Schema<"RoutesResponse">;
export type RouteImageRequest = Schema<"RouteImageRequest">;
export type RouteMovieRequest = Schema<"RouteMovieRequest">;

const base = `${API}/navigator`;

export const listCampuses = (): Promise<CampusSummary[]> => getJson(`${base}/campuses`);

export const getCampus = (name: string, signal?: AbortSignal): Promise<Campus> =>
  getJson(`${base}/campuses/${encodeURIComponent(name)}`, signal);

export const findRoutes = (request: RoutesRequest): Promise<RoutesResponse> =>
  sendJson("POST", `${base}/routes`, request);

/** A route drawn in 3D by the server's renderer, as a PNG. */
export const routeImage = async (request: RouteImageRequest): Promise<Blob> =>
  (await send("POST", `${base}/routes/image`, { json: request })).blob();

/** A movie of a route being followed, drawn by the server's renderer (MP4 or WebM). */
export const routeMovie = async (request: RouteMovieRequest): Promise<Blob> =>
  (await send("POST", `${base}/routes/movie`, { json: request })).blob();
