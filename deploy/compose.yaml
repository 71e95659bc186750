# Several replicas of the service behind a reverse proxy, on one host:
#   docker compose -f deploy/compose.yaml up -d --build          (3 replicas, proxy on :8080)
#   docker compose -f deploy/compose.yaml up -d --scale api=5    (any number)
#   docker compose -f deploy/compose.yaml --profile maps up -d   (also a Dask cluster for
#     workspace maps: kinematics-workspace --scheduler tcp://127.0.0.1:8786 ...)
# The proxy spreads requests over the replicas and retries a request on another replica when
# one fails or dies mid-request (every operation is a pure computation, safe to repeat).
services:
  api:
    image: ${KINEMATICS_IMAGE:-kinematics-service}
    build:
      context: ..
    deploy:
      replicas: 3
      resources:
        limits:
          cpus: "2"
          memory: 1536M
    read_only: true
    tmpfs:
      - /tmp
    environment:
      KINEMATICS_COMPUTE_PROCESSES: "2"
    healthcheck:                 # the image's check, more often (the proxy waits for it)
      interval: 5s
      start_period: 5s
    restart: unless-stopped
    stop_grace_period: 20s
    expose:
      - "8000"

  proxy:
    build:
      context: proxy
      args:
        NGINX_IMAGE: ${NGINX_IMAGE:-nginx:1.27-bookworm}
    image: kinematics-proxy
    depends_on:
      api:
        condition: service_healthy
    ports:
      - "127.0.0.1:${KINEMATICS_PROXY_PORT:-8080}:8080"
    restart: unless-stopped

  # Workspace maps (profile "maps"): a Dask scheduler and single-threaded workers from the
  # project's image; --scale worker=N for more.
  scheduler:
    image: ${KINEMATICS_IMAGE:-kinematics-service}
    profiles: ["maps"]
    command: ["dask", "scheduler", "--port", "8786", "--dashboard-address", ":8787"]
    read_only: true
    tmpfs:
      - /tmp
    healthcheck:
      test: ["CMD", "python", "-c", "import socket; socket.create_connection(('127.0.0.1', 8786), 2)"]
      interval: 5s
      start_period: 5s
    ports:
      - "127.0.0.1:${KINEMATICS_DASK_PORT:-8786}:8786"
    restart: unless-stopped

  worker:
    image: ${KINEMATICS_IMAGE:-kinematics-service}
    profiles: ["maps"]
    command: ["dask", "worker", "tcp://scheduler:8786", "--nthreads", "1", "--memory-limit",
              "1400MiB", "--local-directory", "/tmp"]
    deploy:
      replicas: 2
      resources:
        limits:
          cpus: "1"
          memory: 1536M
    read_only: true
    tmpfs:
      - /tmp
    depends_on:
      scheduler:
        condition: service_healthy
    restart: unless-stopped
