# The app image for docker-compose.yml (services api and worker): the backend package installed
# from backend/ on Debian 12's Python 3.11, the same Debian release the tests run on.
FROM python:3.11-slim-bookworm

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /app
COPY backend/ /app/backend/
RUN pip install /app/backend

# Run unprivileged; /data is created here so a fresh named volume inherits its owner.
RUN useradd --system --create-home --uid 10001 vizmo \
    && mkdir /data \
    && chown vizmo:vizmo /data
USER vizmo
VOLUME /data
EXPOSE 8000

CMD ["vizmo", "serve", "--host", "0.0.0.0", "--port", "8000", "--data", "/data"]
