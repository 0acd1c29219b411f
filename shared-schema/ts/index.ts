/**
 * Short names for the types generated in ./api.d.ts (from ../openapi.json, itself generated
 * from the backend's pydantic models: regenerate with `make schema`). `tsc` checks every
 * alias against the generated file, so a renamed or removed model fails `make schema-check`.
 */
import type { components } from "./api";

export type { components, operations, paths } from "./api";

type Schemas = components["schemas"];

/** Any schema of the OpenAPI components by name, e.g. `Schema<"SceneResponse">`. */
export type Schema<Name extends keyof Schemas> = Schemas[Name];

// REST API bodies (backend/src/vizmo/api/schemas.py)
export type Health = Schemas["Health"];
export type LoginRequest = Schemas["LoginRequest"];
export type User = Schemas["UserOut"];
export type Me = Schemas["Me"];
export type PasswordChange = Schemas["PasswordChange"];
export type UserCreate = Schemas["UserCreate"];
export type UserUpdate = Schemas["UserUpdate"];
export type TokenCreate = Schemas["TokenCreate"];
export type Token = Schemas["TokenOut"];
export type TokenCreated = Schemas["TokenCreated"];
export type WorkspaceCreate = Schemas["WorkspaceCreate"];
export type WorkspaceUpdate = Schemas["WorkspaceUpdate"];
export type Workspace = Schemas["WorkspaceOut"];
export type Member = Schemas["MemberOut"];
export type MemberSet = Schemas["MemberSet"];
export type Role = Schemas["Role"];
/** A file at one revision (the backend's FileOut, titled FileRevision). */
export type FileRevision = Schemas["FileOut"];
export type RestoreRequest = Schemas["RestoreRequest"];
export type EventRecord = Schemas["EventOut"];

// WebSocket messages and event payloads (backend/src/vizmo/api/messages.py)
export type ClientMessage = Schemas["ClientMessage"];
export type ServerMessage = Schemas["ServerMessage"];
export type PingMessage = Schemas["PingMessage"];
export type SceneEditMessage = Schemas["SceneEditMessage"];
export type HelloMessage = Schemas["HelloMessage"];
export type EventMessage = Schemas["EventMessage"];
export type ErrorMessage = Schemas["ErrorMessage"];
export type PongMessage = Schemas["PongMessage"];
export type ClientMessageType = ClientMessage["type"];
export type ServerMessageType = ServerMessage["type"];
/** The client message of one type, e.g. `ClientMessageOf<"ping">`. */
export type ClientMessageOf<Type extends ClientMessageType> = Extract<ClientMessage, { type: Type }>;
/** The server message of one type, e.g. `ServerMessageOf<"hello">`. */
export type ServerMessageOf<Type extends ServerMessageType> = Extract<ServerMessage, { type: Type }>;

export type ChangedFile = Schemas["ChangedFile"];
export type FilesChanged = Schemas["FilesChanged"];
export type PresentUser = Schemas["PresentUser"];
export type PresenceChanged = Schemas["PresenceChanged"];
export type AppliedEdit = Schemas["AppliedEdit"];
export type DraftDiscarded = Schemas["DraftDiscarded"];
/** Event kind -> its payload model. */
export type EventPayloads = Schemas["EventPayloads"];
export type EventKind = keyof EventPayloads;
/** The payload of an event of one kind, e.g. `EventPayload<"files_changed">`. */
export type EventPayload<Kind extends EventKind> = EventPayloads[Kind];

// Edits of the scene's files (backend/src/vizmo/editing/edits.py, backend/src/vizmo/api/drafts.py)
export type EditRequest = Schemas["EditRequest"];
export type Edit = EditRequest["edit"];
export type EditOp = Edit["op"];
/** The edit of one op, e.g. `EditOf<"put_nodes">`. */
export type EditOf<Op extends EditOp> = Extract<Edit, { op: Op }>;
export type EdgeRow = Schemas["EdgeRow"];
export type FileState = Schemas["FileState"];
export type SaveRequest = Schemas["SaveRequest"];
export type MultiBody = Schemas["MultiBody"];
export type Body = Schemas["Body"];
export type Transform = Schemas["Transform"];
export type Joint = Schemas["Joint"];
export type Boundary = Schemas["Boundary"];

// The scene document (backend/src/vizmo/scene/document.py)
export type SceneDocument = Schemas["SceneDocument"];
export type SceneBoundary = Schemas["SceneBoundary"];
export type SceneDof = Schemas["SceneDof"];
export type SceneBody = Schemas["SceneBody"];
export type SceneMultiBody = Schemas["SceneMultiBody"];
export type SceneMesh = Schemas["SceneMesh"];
export type SceneQuery = Schemas["SceneQuery"];
export type SceneRoadmap = Schemas["SceneRoadmap"];
export type ScenePath = Schemas["ScenePath"];

// Validity of what the scene shows (backend/src/vizmo/scene/validity.py)
export type PathValidity = Schemas["PathValidity"];

// A roadmap node or edge the viewer picks (backend/src/vizmo/scene/roadmap_items.py)
export type RoadmapNodeInfo = Schemas["RoadmapNodeInfo"];
export type RoadmapEdgeInfo = Schemas["RoadmapEdgeInfo"];

// Binary buffer layouts (backend/src/vizmo/scene/layouts.py; the data is ../buffers.json)
export type BufferLayout = Schemas["BufferLayout"];
export type BufferSection = Schemas["BufferSection"];
/** Buffer kind -> its layout: the type of ../buffers.json. */
export type BufferLayouts = Schemas["BufferLayouts"];
export type BufferDtype = BufferSection["dtype"];
