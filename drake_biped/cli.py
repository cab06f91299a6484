"""The apps' entry point: a mistake in the user's input ends the app with one line, not a traceback.

Every app's `main(argv)` goes through `run`:

    from drake_biped import cli

    def main(argv=None) -> int:
        parser = cli.ArgumentParser(description=...)
        ...

    if __name__ == "__main__":
        sys.exit(cli.run(main))

A mistake in a scenario, gait, sweep or model file or in a command-line argument raises a
`UserInputError` (or a subclass: ScenarioError, ModelFileError, PoseError, ...) whose message
names the file, the key and what to change; `run` prints it as `error: <message>` on one line and
returns EXIT_USER_ERROR. Anything else is a bug of ours and keeps its traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

EXIT_USER_ERROR = 2  # like argparse's usage errors
EXIT_INTERRUPTED = 130


class UserInputError(ValueError):
    """A mistake in the user's input (a file or an argument). The message is one line naming the
    file, the key and what to change."""


class ArgumentError(UserInputError):
    """A command-line argument is missing, unknown or has a bad value."""


class InputFileError(UserInputError, FileNotFoundError):
    """A file or folder the user named is missing or is not what the app reads."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse with a one-line error (`error: <prog>: <what>; see --help`) raised as an
    ArgumentError instead of a usage block and exit(2); --help still prints and exits 0."""

    def error(self, message: str):
        raise ArgumentError(f"{self.prog}: {message} (see --help)")


def one_line(message: str) -> str:
    """`message` folded onto one line (a parser's multi-line message keeps all its words)."""
    return " ".join(part.strip() for part in str(message).splitlines() if part.strip())


def existing_file(text: str) -> Path:
    """An argparse `type=` for an input file that must exist."""
    path = Path(text).expanduser()
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"file {text!r} not found")
    return path


def run_folder(text: str) -> Path:
    """An argparse `type=` for a run folder (summary.json and log.npz, apps/simulate.py)."""
    path = Path(text).expanduser()
    for name in ("summary.json", "log.npz"):
        if not (path / name).is_file():
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a run folder (no {name}): run apps/simulate.py first"
            )
    return path


def positive_float(text: str) -> float:
    """An argparse `type=` for a positive number (a duration, a period)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be positive")
    return value


def run(main: Callable[..., int | None], argv: Sequence[str] | None = None) -> int:
    """Calls `main(argv)` (or `main()` when argv is None) and returns its exit status; a
    UserInputError becomes one line on stderr and EXIT_USER_ERROR."""
    try:
        status = main() if argv is None else main(list(argv))
    except UserInputError as e:
        print(f"error: {one_line(e)}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return int(status or 0)
