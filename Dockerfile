# The same environment as scripts/setup.sh, built by that very script from the same pinned
# requirement files (tests/test_setup.py checks that the two stay in step).
FROM python:3.11-slim-bookworm
WORKDIR /opt/climbtime
COPY requirements.txt requirements-dev.txt pyproject.toml README.md ./
COPY scripts/setup.sh scripts/setup.sh
COPY pipeline pipeline
RUN ./scripts/setup.sh
COPY . .
ENV PATH="/opt/climbtime/.venv/bin:${PATH}"
ENTRYPOINT ["climbtime"]
CMD ["demo", "--out", "/runs/demo"]
