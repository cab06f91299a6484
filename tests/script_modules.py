"""The repository's scripts (apps/, diagrams/studies/) as modules for the tests: each loaded
once, by its path, under its file's stem in sys.modules (a study's classes are looked up by
their module's name, e.g. by LoopProfiler)."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def load_script(path: str):
    """The module of the script at `path` (relative to the repository's root), loaded on the
    first call and the same module after."""
    file = ROOT / path
    module = sys.modules.get(file.stem)
    if module is None or Path(getattr(module, "__file__", "") or "") != file:
        spec = importlib.util.spec_from_file_location(file.stem, file)
        module = importlib.util.module_from_spec(spec)
        sys.modules[file.stem] = module
        spec.loader.exec_module(module)
    return module
