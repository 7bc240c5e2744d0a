#!/usr/bin/env bash
# The project's test command: install, lint, format check, type check, tests.
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip install --quiet --disable-pip-version-check -e '.[dev]'
ruff check .
ruff format --check .
mypy
python -m pytest -q -p no:cacheprovider
