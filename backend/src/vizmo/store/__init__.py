"""The service's persistence: users, sessions and API tokens, workspaces and their members,
files with every revision kept (blobs content-addressed on disk), and the event log that the
WebSocket replays. SQLite by default, PostgreSQL through a URL; the schema is migrated by
Alembic."""
