# Built by scripts/setup.sh from the same pinned requirement files as a checkout (tests/test_setup.py
# checks that the two stay in step). Two targets; the last, runtime, is what a plain `docker build` gives:
#   docker build --target runtime -t climbtime .   the CLI: runtime + SfM extra, no dev tools, no chromium
#   docker build --target dev -t climbtime-dev .   development and CI: + pytest, ruff, chromium, tests, fixtures
# A planar-walls-only runtime (no pycolmap / open3d, ~1 GB less):
#   docker build --target runtime --build-arg SETUP_OPTIONS="--runtime --without-sfm" -t climbtime-planar .
FROM python:3.11-slim-bookworm AS base
WORKDIR /opt/climbtime
ENV PIP_NO_CACHE_DIR=1 PIP_DISABLE_PIP_VERSION_CHECK=1
COPY requirements.txt requirements-sfm.txt requirements-dev.txt pyproject.toml README.md ./
COPY scripts/setup.sh scripts/setup.sh
COPY pipeline pipeline

FROM base AS dev
RUN ./scripts/setup.sh && rm -rf /var/lib/apt/lists/*
COPY . .
ENV PATH="/opt/climbtime/.venv/bin:${PATH}"
CMD [".ci/run"]

FROM base AS runtime
ARG SETUP_OPTIONS="--runtime"
RUN ./scripts/setup.sh ${SETUP_OPTIONS} && rm -rf /var/lib/apt/lists/*
ENV PATH="/opt/climbtime/.venv/bin:${PATH}"
ENTRYPOINT ["climbtime"]
CMD ["demo", "--out", "/runs/demo"]
