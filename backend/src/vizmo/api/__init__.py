"""The web service: FastAPI REST routes under ``/api/v1``, the workspace WebSocket, and the
app that serves them (``vizmo serve``)."""
