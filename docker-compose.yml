# Vizmo Web in production: PostgreSQL, Redis, the API and the job workers.
#
# This mirrors what the tests start for real, and must be kept in step with it by hand:
# tests/servers.py starts PostgreSQL and Redis servers from Debian 12's packages (postgresql-15,
# redis-server 7), and the tests start the API (`vizmo serve`) and workers (`vizmo worker`) as
# processes with the same VIZMO_* settings. tests/test_compose.py checks this file's structure.
#
#   VIZMO_ADMIN_PASSWORD=... docker compose up -d --build

x-app: &app
  build: .
  image: vizmo:latest
  environment: &app-environment
    VIZMO_DATABASE_URL: postgresql+psycopg://vizmo:vizmo@postgres:5432/vizmo
    VIZMO_JOBS: celery
    VIZMO_REDIS_URL: redis://redis:6379/0
    VIZMO_ADMIN_PASSWORD: ${VIZMO_ADMIN_PASSWORD:?set VIZMO_ADMIN_PASSWORD to the admin password}
  volumes:
    - appdata:/data
  depends_on:
    postgres:
      condition: service_healthy
    redis:
      condition: service_healthy
  restart: unless-stopped

services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_USER: vizmo
      POSTGRES_PASSWORD: vizmo
      POSTGRES_DB: vizmo
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "vizmo", "-d", "vizmo"]
      interval: 5s
      timeout: 5s
      retries: 10
    restart: unless-stopped

  redis:
    image: redis:7
    # Every write logged: the jobs waiting in the queue survive a Redis restart (with
    # snapshots only, those since the last would fail as lost by the queue).
    command: ["redis-server", "--appendonly", "yes"]
    volumes:
      - redisdata:/data
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 5s
      retries: 10
    restart: unless-stopped

  api:
    <<: *app
    command: ["vizmo", "serve", "--host", "0.0.0.0", "--port", "8000", "--data", "/data"]
    ports:
      - "8000:8000"
    healthcheck:
      # No curl in the slim image: ask with the Python that runs the app.
      test:
        - CMD
        - python
        - -c
        - >-
          import sys, urllib.request;
          sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/api/v1/health', timeout=5).status != 200)
      interval: 10s
      timeout: 10s
      retries: 5
      start_period: 20s

  worker:
    <<: *app
    command: ["vizmo", "worker"]
    healthcheck:
      # A worker serves no HTTP: healthy while it can reach its broker (Redis answers PING).
      test:
        - CMD
        - python
        - -c
        - >-
          import os, socket, sys, urllib.parse;
          url = urllib.parse.urlsplit(os.environ['VIZMO_REDIS_URL']);
          broker = socket.create_connection((url.hostname, url.port or 6379), timeout=5);
          broker.sendall(b'PING\r\n');
          sys.exit(not broker.recv(16).startswith(b'+PONG'))
      interval: 30s
      timeout: 10s
      retries: 3

volumes:
  pgdata:
  redisdata:
  appdata:
