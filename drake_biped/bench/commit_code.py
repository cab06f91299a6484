"""Another commit's modules imported beside today's, in this process: the A/B studies of the
tick's code (diagrams/studies/human_tick_ab.py, zmp_tick_ab.py), which point the copies' imports
at each other before importing them."""

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[2]


def source_at(commit: str, path: str) -> str:
    """The text of `path` (from the repository's root) at `commit` (`git show`)."""
    return subprocess.run(
        ["git", "show", f"{commit}:{path}"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout


def import_source(text: str, name: str, folder: Path) -> ModuleType:
    """`text` imported as the module `name` (in sys.modules) from a file of `folder` (a file:
    numba caches a module's kernels beside it)."""
    file = folder / f"{name}.py"
    file.write_text(text)
    spec = importlib.util.spec_from_file_location(name, file)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
