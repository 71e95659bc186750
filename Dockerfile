# The kinematics service. Build: docker build -t kinematics-service .
# Run:   docker run --rm -p 8000:8000 kinematics-service
# Settings are environment variables (KINEMATICS_PORT, KINEMATICS_WORKERS, KINEMATICS_MAX_LINKS,
# KINEMATICS_MAX_CONFIGURATIONS, KINEMATICS_MAX_BODY_BYTES, ...), e.g. -e KINEMATICS_WORKERS=2.

FROM python:3.11-slim AS build
WORKDIR /src
COPY pyproject.toml README.md ./
COPY kinematics ./kinematics
COPY service ./service
COPY templates ./templates
RUN python -m venv /opt/venv && /opt/venv/bin/pip install --no-cache-dir .
# Compile the kernels now: numba's cache lands beside the package, and the service starts warm.
RUN /opt/venv/bin/python -c "from kinematics import _kernel; _kernel.warm_up(parallel=False)"

FROM python:3.11-slim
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
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
    CMD ["python", "-c", "import os, urllib.request; urllib.request.urlopen('http://127.0.0.1:' + os.environ.get('KINEMATICS_PORT', '8000') + '/healthz', timeout=4)"]
CMD ["kinematics-service"]
