# The kinematics service. Build: docker build -t kinematics-service .
# Run:   docker run --rm -p 8000:8000 kinematics-service
# Settings are environment variables (KINEMATICS_PORT, KINEMATICS_WORKERS, KINEMATICS_MAX_LINKS,
# KINEMATICS_MAX_CONFIGURATIONS, KINEMATICS_MAX_BODY_BYTES, ...), e.g. -e KINEMATICS_WORKERS=2.
#
# Build arguments (defaults need nothing but Docker Hub):
#   PYTHON_IMAGE    the base of both stages: CPython 3.11 with venv, python3 on PATH.
#   BUILD_CA_IMAGE  an image whose /etc/ssl/certs/ca-certificates.crt pip trusts in the build
#                   stage only (behind a TLS-intercepting proxy: an image holding the host's
#                   bundle). The final stage never sees it.
ARG PYTHON_IMAGE=python:3.11-slim
ARG BUILD_CA_IMAGE=${PYTHON_IMAGE}

FROM ${BUILD_CA_IMAGE} AS ca

FROM ${PYTHON_IMAGE} AS build
WORKDIR /src
COPY --from=ca /etc/ssl/certs/ca-certificates.crt /tmp/build-ca.crt
COPY pyproject.toml README.md ./
COPY kinematics ./kinematics
COPY service ./service
COPY templates ./templates
RUN python3 -m venv /opt/venv \
    && PIP_CERT=/tmp/build-ca.crt /opt/venv/bin/pip install --no-cache-dir --no-compile . \
    && /opt/venv/bin/pip uninstall --yes pip \
    && find /opt/venv -name '__pycache__' -prune -exec rm -rf {} +
# Compile the kernels now: numba's cache lands beside the package, and the service starts warm.
# Python's own bytecode too, so that a read-only root filesystem costs nothing at start.
# (-P: import the installed package, not the sources in the working directory.)
RUN /opt/venv/bin/python -P -c "import kinematics as K; K.warm_up()" \
    && /opt/venv/bin/python -m compileall -q /opt/venv/lib

FROM ${PYTHON_IMAGE}
ARG PYTHON_IMAGE
ARG VERSION=0.1.0
ARG REVISION=unknown
LABEL org.opencontainers.image.title="kinematics-service" \
      org.opencontainers.image.description="Geometry, direct and differential kinematics of serial manipulators over HTTP, and the course report" \
      org.opencontainers.image.version="${VERSION}" \
      org.opencontainers.image.licenses="MIT" \
      org.opencontainers.image.revision="${REVISION}" \
      org.opencontainers.image.base.name="${PYTHON_IMAGE}"
COPY --from=build /opt/venv /opt/venv
# numba reads its cache only where it may also write: the kernels' cache belongs to the user.
RUN useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin kinematics \
    && chown -R 10001 /opt/venv/lib/python3.11/site-packages/kinematics/__pycache__
USER 10001
ENV PATH="/opt/venv/bin:$PATH" \
    PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    KINEMATICS_HOST=0.0.0.0 \
    KINEMATICS_PORT=8000
EXPOSE 8000
# The service handles SIGTERM itself (graceful shutdown within KINEMATICS_SHUTDOWN_TIMEOUT);
# exec form keeps it PID 1 with no shell in between.
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
    CMD ["/opt/venv/bin/python", "-c", "import os, urllib.request; urllib.request.urlopen('http://127.0.0.1:' + os.environ.get('KINEMATICS_PORT', '8000') + '/healthz', timeout=4)"]
CMD ["kinematics-service"]
