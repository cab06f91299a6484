"""Fuzzing the shipped scenarios: every mutated file either runs or fails with one line.

Each shipped scenario (diagrams/*.yaml, diagrams/studies/*.yaml) is mutated textually, seeded
(wrong types, out-of-range numbers, missing, renamed and unknown keys, unknown variant tags,
truncated files, invalid YAML). A mutant must either load and then build and simulate a few
control ticks without an exception, or fail to load with a UserInputError whose message is one
line naming the file. Anything else (another exception, a multi-line message, an alarm from a
hang) fails the test with the mutant's text.
"""

from __future__ import annotations

import dataclasses
import random
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from drake_biped.cli import UserInputError
from drake_biped.run import simulate
from drake_biped.scenario import load_scenario_string

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted((ROOT / "diagrams").glob("*.yaml")) + sorted(
    (ROOT / "diagrams" / "studies").glob("*.yaml")
)
SEED = 14
MUTANTS_PER_FILE = max(12, -(-240 // max(len(SHIPPED), 1)))  # at least 240 mutants in all
SOURCE = "fuzz.yaml"
TICKS = 0.003  # simulated time of a mutant that loads [s]
HANG_SECONDS = 60  # a mutant that takes longer counts as a hang

KINDS = (
    "wrong_type",
    "number",
    "missing",
    "renamed",
    "unknown",
    "tag",
    "truncated",
    "invalid_yaml",
)
KEY_LINE = re.compile(r"^(\s*)([A-Za-z_]\w*):(.*)$")
WRONG_TYPES = ["abc", "[1, 2]", "{a: 1}", "true", "null", "''", "!Bogus {}"]
NUMBERS = ["-1", "0", "-1e9", "1e9", ".nan", ".inf", "-.inf", "1e-12", "3"]
INTEGERS = ["-1", "0", "1", "2", "1000000"]
BROKEN_YAML = ["\t", ": : :", "[", "key: [1, 2", "- - -", "'unclosed", "a: b: c", "&x *y"]


def _key_lines(lines: list[str]) -> list[int]:
    return [i for i, line in enumerate(lines) if KEY_LINE.match(line)]


def _scalar(rest: str) -> str:
    return rest.split("#", 1)[0].strip()


def _block_end(lines: list[str], i: int) -> int:
    """The index after line i's block (the lines indented deeper than it)."""
    indent = len(lines[i]) - len(lines[i].lstrip())
    j = i + 1
    while j < len(lines) and (
        not lines[j].strip() or len(lines[j]) - len(lines[j].lstrip()) > indent
    ):
        j += 1
    return j


def mutate(text: str, rng: random.Random) -> tuple[str, str]:
    """(kind, mutated text) of one random mutation of a scenario file's text."""
    lines = text.splitlines()
    keys = _key_lines(lines)
    kind = rng.choice(KINDS + ("number",))  # numbers twice as often: the ranges
    i = rng.choice(keys)
    indent, key, rest = KEY_LINE.match(lines[i]).groups()
    value = _scalar(rest)
    if kind == "wrong_type":
        lines[i] = f"{indent}{key}: {rng.choice(WRONG_TYPES)}"
    elif kind == "number":
        number = re.compile(r"-?[\d.]+(e-?\d+)?")
        numeric = [k for k in keys if number.fullmatch(_scalar(KEY_LINE.match(lines[k])[3]))]
        if numeric:
            i = rng.choice(numeric)
            indent, key, rest = KEY_LINE.match(lines[i]).groups()
            value = _scalar(rest)
        pool = INTEGERS if re.fullmatch(r"-?\d+", value) else NUMBERS
        lines[i] = f"{indent}{key}: {rng.choice(pool)}"
    elif kind == "missing":
        del lines[i : _block_end(lines, i)]
    elif kind == "renamed":
        lines[i] = f"{indent}{key}{rng.choice(['_typo', 's', 'X'])}:{rest}"
    elif kind == "unknown":
        lines.insert(i, f"{indent}bogus_key: 1")
    elif kind == "tag":
        tagged = [k for k in keys if "!" in lines[k]]
        if tagged:
            i = rng.choice(tagged)
        lines[i] = re.sub(r"!(\w+)", lambda m: "!" + m.group(1)[:-1], lines[i]) + (
            "" if "!" in lines[i] else " !Bogus"
        )
    elif kind == "truncated":
        cut = rng.randrange(len(text))
        return kind, text[:cut]
    else:
        lines.insert(rng.randrange(len(lines) + 1), rng.choice(BROKEN_YAML))
    return kind, "\n".join(lines) + "\n"


def mutants() -> list[tuple[str, str, str]]:
    """(id, kind, text) of every mutant, the same on every run."""
    rng = random.Random(SEED)
    out = []
    for path in SHIPPED:
        text = path.read_text()
        for n in range(MUTANTS_PER_FILE):
            kind, mutated = mutate(text, rng)
            out.append((f"{path.stem}-{n}-{kind}", kind, mutated))
    return out


MUTANTS = mutants()


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang(f"no answer within {HANG_SECONDS} s")


def outcome(text: str) -> str:
    """'error' (a one-line UserInputError naming the file) or 'ran'; raises on anything else."""
    try:
        scenario = load_scenario_string(text, source=SOURCE)
    except UserInputError as e:
        message = str(e)
        assert "\n" not in message, f"a multi-line message: {message!r}"
        assert message.startswith(SOURCE), f"the message does not name the file: {message!r}"
        return "error"
    simulation = simulate(dataclasses.replace(scenario, duration=TICKS), progress=False)
    assert simulation.run["sim_time_s"] > 0
    return "ran"


def test_enough_mutants():
    assert len(MUTANTS) >= 200
    assert len({kind for _, kind, _ in MUTANTS}) == len(KINDS)  # every kind drawn


def test_mutants_are_deterministic():
    assert mutants() == MUTANTS


@pytest.mark.parametrize("mutant", MUTANTS, ids=[m[0] for m in MUTANTS])
def test_mutant_runs_or_fails_with_one_line(mutant):
    name, kind, text = mutant
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_SECONDS)
    try:
        result = outcome(text)
    except BaseException as e:
        if isinstance(e, AssertionError):
            raise
        raise AssertionError(f"{name}: {type(e).__name__}: {e}\n--- mutant ---\n{text}") from e
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert result in ("error", "ran")


def test_mutation_kinds_fail_where_they_must():
    """A renamed or an unknown key never loads: the fuzz test is not passing by ignoring keys."""
    for _, kind, text in MUTANTS:
        if kind in ("renamed", "unknown"):
            with pytest.raises(UserInputError, match="unknown key"):
                load_scenario_string(text, source=SOURCE)


# ---- the app's own path, in a subprocess for a sample -----------------------------------------
BAD_INPUTS = {
    "invalid_yaml": ("task: !Stand {\n  foo: [1,\n", "not valid YAML"),
    "bad_urdf": ("model: {urdf}\n", "is not a valid model"),
    "out_of_reach": ("initial_pose:\n  hip_height: 1.5\n", "initial_pose: hip-ankle distance"),
    "unknown_key": ("durration: 1.0\n", "unknown key 'durration'"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_simulate_app_prints_one_line(case, tmp_path):
    text, expected = BAD_INPUTS[case]
    urdf = tmp_path / "broken.urdf"
    urdf.write_text('<robot name="x"><link name="a"><inertial><mass value="abc"/>\n')
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text.replace("{urdf}", str(urdf)))
    result = subprocess.run(
        [sys.executable, str(ROOT / "apps" / "simulate.py"), "--scenario", str(scenario)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"error: {scenario}") and expected in lines[0], lines[0]
    assert "Traceback" not in result.stderr


# ---- YAML 1.1's unsigned exponent: `1.0e6` is text -------------------------------------------
FLOAT_LINE = re.compile(r"-?\d+\.\d*")


def _unsigned_exponent_mutants(text: str) -> list[tuple[str, str]]:
    """(key, text) for every scalar float line of `text` rewritten as `<value>e0` (same number,
    an exponent without a sign: a string under YAML 1.1)."""
    lines = text.splitlines()
    out = []
    for i, line in enumerate(lines):
        match = KEY_LINE.match(line)
        if match and FLOAT_LINE.fullmatch(_scalar(match[3])):
            indent, key, rest = match.groups()
            mutated = [*lines[:i], f"{indent}{key}: {_scalar(rest)}e0", *lines[i + 1 :]]
            out.append((key, "\n".join(mutated) + "\n"))
    return out


def test_an_unsigned_exponent_names_the_key_and_the_fix(tmp_path):
    """Every float of every shipped scenario and sweep written `0.21e0` fails with one line that
    names the key and says to write the number with a signed exponent (or without one)."""
    from drake_biped.analysis.sweep import load_sweep

    checked = 0
    for path in SHIPPED:
        for key, text in _unsigned_exponent_mutants(path.read_text()):
            with pytest.raises(UserInputError, match=rf"{key}' must be a float, got .*e\+0") as e:
                load_scenario_string(text, source=SOURCE)
            assert "\n" not in str(e.value) and str(e.value).startswith(SOURCE)
            checked += 1
    sweep = tmp_path / "sweep.yaml"
    for path in sorted((ROOT / "diagrams" / "sweeps").glob("*.yaml")):
        for key, text in _unsigned_exponent_mutants(path.read_text()):
            sweep.write_text(text)
            with pytest.raises(UserInputError, match=rf"{key}' must be a float, got .*e\+0"):
                load_sweep(sweep)
            checked += 1
    assert checked > 200
