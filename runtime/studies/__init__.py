"""The shipped studies (the paper's Case A, Case B and the robustness study), as study files
a user can copy and edit: `simulate case-a` runs runtime/studies/case-a.yaml."""
from __future__ import annotations

from pathlib import Path

FOLDER = Path(__file__).resolve().parent


def shipped() -> dict[str, Path]:
    """Name -> study file, in name order."""
    return {p.stem: p for p in sorted(FOLDER.glob("*.yaml"))}


def find(name_or_path: str) -> Path | None:
    """A shipped study by name, or the study file at that path; None if neither exists."""
    if name_or_path in shipped():
        return shipped()[name_or_path]
    path = Path(name_or_path).expanduser()
    return path if path.is_file() else None
