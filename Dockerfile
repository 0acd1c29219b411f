# The app image for docker-compose.yml (services api and worker): the backend package installed
# from backend/ on Debian 12's Python 3.11, the same Debian release the tests run on, with the
# web app built beside it by Node 20 (a build stage: no Node in the image).

# The web app (frontend/, vite). Its build imports the TypeScript types of ../shared-schema/ts,
# so shared-schema/ sits beside it as in the repository. The dependencies are installed from
# the lock file before the sources are copied, so a change of sources reuses that layer.
FROM node:20-bookworm-slim AS frontend
WORKDIR /build/frontend
COPY shared-schema/ /build/shared-schema/
COPY frontend/package.json frontend/package-lock.json /build/frontend/
RUN npm ci --no-audit --no-fund
COPY frontend/ /build/frontend/
RUN npm run build

FROM python:3.11-slim-bookworm

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /app
COPY backend/ /app/backend/
RUN pip install /app/backend

# The built web app, where the settings look for it (an installed package has no checkout).
COPY --from=frontend /build/frontend/dist/ /app/frontend/dist/
ENV VIZMO_FRONTEND=/app/frontend/dist

# Run unprivileged; /data is created here so a fresh named volume inherits its owner.
RUN useradd --system --create-home --uid 10001 vizmo \
    && mkdir /data \
    && chown vizmo:vizmo /data
USER vizmo
VOLUME /data
EXPOSE 8000

CMD ["vizmo", "serve", "--host", "0.0.0.0", "--port", "8000", "--data", "/data"]
