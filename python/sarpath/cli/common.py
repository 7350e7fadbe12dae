"""What every command shares: the consoles and the one-line error exit."""

from __future__ import annotations

import re
from pathlib import Path
from typing import NoReturn

import typer
from rich.console import Console

console = Console()
err_console = Console(stderr=True)


#: the lasers `--sensor` names (scenario.sensors.PRESETS), for the commands' help
LASERS = "hokuyo (the thesis' rigid level one), spinning-hokuyo, narrow-hokuyo (one that sees little), lidar3d"


def fail(message: object, code: int = 2) -> NoReturn:
    """Print `error: message` on stderr and exit with `code` (2: bad input)."""
    err_console.print(f"[red]error:[/red] {message}", markup=True, highlight=False)
    raise typer.Exit(code)


def writable_folder(folder: Path) -> Path:
    """`folder`, created if needed, or ValueError saying why it cannot be
    written to (checked before a long run, not after it)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".sarpath-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise ValueError(f"cannot write to {folder}: {e.strerror or e}") from None
    return folder


def writable_folders(*folders: Path | None) -> None:
    """`writable_folder` of each folder given (None: no such output)."""
    for folder in folders:
        if folder is not None:
            writable_folder(folder)


def split_list(text: str) -> list[str]:
    """Comma-separated items; a comma inside brackets (a planner's
    overrides, `ompl:BITstar[max_checks=6000,time_limit=60]`) does not split."""
    return [x.strip() for x in re.findall(r"(?:[^,\[]|\[[^\]]*\]?)+", text) if x.strip()]
