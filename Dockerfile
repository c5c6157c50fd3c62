# gg-attitude service image: slim Python, pinned dependencies in their own layer, non-root.
FROM python:3.11.7-slim-bookworm

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    NUMBA_CACHE_DIR=/tmp/numba-cache

WORKDIR /srv/gg-attitude

# Dependencies first: this layer is rebuilt only when the lock changes.
COPY requirements.lock ./
RUN pip install --no-cache-dir -r requirements.lock

# Then the source.
COPY pyproject.toml README.md ./
COPY core ./core
COPY app ./app
RUN pip install --no-cache-dir --no-deps . \
    && groupadd --gid 10001 gg \
    && useradd --no-log-init --create-home --uid 10001 --gid 10001 gg

# Compile the integrators (nonlinear attitude, eccentric pitch) once into the image's numba cache, so a container's
# start-up only loads it (about 0.3 s instead of several seconds of compilation).
RUN python -c "from core import eccentric_pitch, nonlinear; nonlinear.warm_up(); eccentric_pitch.warm_up()" \
    && chmod -R a+rwX /tmp/numba-cache

# The user gg, by number so any host resolves it.
USER 10001:10001
EXPOSE 8000

HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status == 200 else 1)"]

CMD ["python", "-m", "app.server", "--host", "0.0.0.0", "--port", "8000"]
