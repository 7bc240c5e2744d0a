"""Write openapi/openapi.json from the app and regenerate the Python client in client/.

    python scripts/generate_client.py           # rewrite both
    python scripts/generate_client.py --check   # exit 1 if either differs from the app

The client is made by openapi-python-client (the version pinned in pyproject.toml) from the
committed document, with scripts/client-config.yaml, as the bare package
client/topoctl_client; its packaging, client/pyproject.toml (``pip install ./client``), is
written by hand and left alone. ``--check`` regenerates into a temporary folder and
compares file by file, so it never touches the tree.
"""

from __future__ import annotations

import argparse
import filecmp
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCUMENT = ROOT / "openapi" / "openapi.json"
CLIENT = ROOT / "client" / "topoctl_client"
CONFIG = ROOT / "scripts" / "client-config.yaml"
# Files beside the package the generator does not make (kept across regeneration).
OWN_FILES: set[str] = set()


def generate(document: Path, out: Path) -> None:
    """Run openapi-python-client on ``document`` into the new folder ``out``."""
    cmd = [
        sys.executable, "-m", "openapi_python_client", "generate",
        "--path", str(document), "--output-path", str(out), "--config", str(CONFIG),
        "--meta", "none", "--overwrite", "--fail-on-warning",
    ]  # fmt: skip
    subprocess.run(cmd, check=True, cwd=out.parent, capture_output=True, text=True)


def differences(a: Path, b: Path) -> list[str]:
    """Relative paths that differ between two trees (missing on either side included)."""

    def files(root: Path) -> set[str]:
        return {
            str(p.relative_to(root))
            for p in root.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts and p.name not in OWN_FILES
        }

    fa, fb = files(a), files(b)
    out = sorted(fa ^ fb)
    out += [f for f in sorted(fa & fb) if not filecmp.cmp(a / f, b / f, shallow=False)]
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare only")
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from topoctl.service_commands import openapi_document

    text = openapi_document()
    if args.check:
        stale = DOCUMENT.read_text(encoding="utf-8") != text if DOCUMENT.exists() else True
        with tempfile.TemporaryDirectory() as tmp:
            generated = Path(tmp) / CLIENT.name
            generate(DOCUMENT, generated)
            diff = differences(generated, CLIENT)
        if stale:
            print(f"{DOCUMENT.relative_to(ROOT)} differs from the app's document")
        for path in diff:
            print(f"{CLIENT.relative_to(ROOT)}/{path} differs from the generated client")
        return 1 if stale or diff else 0
    DOCUMENT.parent.mkdir(parents=True, exist_ok=True)
    DOCUMENT.write_text(text, encoding="utf-8")
    with tempfile.TemporaryDirectory() as tmp:
        generated = Path(tmp) / CLIENT.name
        generate(DOCUMENT, generated)
        if CLIENT.exists():
            shutil.rmtree(CLIENT)
        shutil.copytree(generated, CLIENT)
    print(f"wrote {DOCUMENT.relative_to(ROOT)} and {CLIENT.relative_to(ROOT)}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
