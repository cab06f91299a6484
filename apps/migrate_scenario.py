"""Rewrites scenario files of the schema before issue 9 into task variants, in place.

python apps/migrate_scenario.py FILE.yaml ...

Before: `controller: {kind: stand | zmp_walking | unified_qp, synthesis_zmp, switching, ...}`
with top-level `gait:` and `planner:`. After: `task: !Stand {}`, `task: !ZmpWalking {gait,
planner, switching}` or `task: !UnifiedZmpWalking {synthesis_zmp, gait, mpc, switching}` (the
unified QP's `mpc` takes neither `solver` nor `replan_period`), `controller: {period, qp}`; the
CLF-QP's ZMP bounds are dropped where they repeat the gait's (they default to them now). Line
based, comments kept; a file already migrated is left alone.
"""

import re
import sys
from pathlib import Path

from drake_biped import cli

TAGS = {"stand": "!Stand", "zmp_walking": "!ZmpWalking", "unified_qp": "!UnifiedZmpWalking"}
NOT_UNIFIED = ("replan_period", "solver:", "replan_period and solver", "with controller.qp.solver")


def _blocks(lines: list[str]) -> list[tuple[str | None, list[str]]]:
    """Top-level blocks: (key or None for comments, its lines)."""
    out: list[tuple[str | None, list[str]]] = []
    for line in lines:
        m = re.match(r"^([a-z_]+):", line)
        if m:
            out.append((m.group(1), [line]))
        elif out and out[-1][0] is not None and (line.startswith(" ") or not line.strip()):
            out[-1][1].append(line)
        else:
            out.append((None, [line]))
    return out


def migrate(text: str) -> str:
    if re.search(r"^task:", text, re.M):
        return text
    blocks = _blocks(text.split("\n"))
    by_key = {k: b for k, b in blocks if k}
    kind, synthesis, switching, controller = "stand", None, [], []
    lines = by_key.get("controller", ["controller:"])
    i = 0
    while i < len(lines):
        line = lines[i]
        if m := re.match(r"^  kind: *([a-z_]+)", line):
            kind = m.group(1)
        elif line.startswith("  synthesis_zmp:"):
            synthesis = line
        elif line.startswith("  switching:"):
            switching.append(line)
            while i + 1 < len(lines) and lines[i + 1].startswith("    "):
                i += 1
                switching.append(lines[i])
        else:
            controller.append(line)
        i += 1
    task = [f"task: {TAGS[kind]}" + (" {}" if kind == "stand" else "")]
    if kind != "stand":
        task += [synthesis] if synthesis else []
        for key, name in (
            ("gait", "gait"),
            ("planner", "planner" if kind == "zmp_walking" else "mpc"),
        ):
            body = by_key.get(key, [key + ":"])[1:]
            if kind == "unified_qp" and key == "planner":
                body = [b for b in body if not any(w in b for w in NOT_UNIFIED)]
            task += [f"  {name}:"] + ["  " + b if b.strip() else b for b in body]
        task += ["  " + s for s in switching]
        gait = "\n".join(by_key.get("gait", []))
        for bound in ("zmp_back", "zmp_front"):
            g = re.search(rf"{bound}: (\S+)", gait)
            if g:
                controller = [c for c in controller if c.strip() != f"{bound}: {g.group(1)}"]
    out: list[str] = []
    for key, block in blocks:
        if key in ("gait", "planner", "seed"):
            continue
        out += task + controller if key == "controller" else block
    if "controller" not in by_key:
        out += task
    return "\n".join(out)


def main(argv=None) -> int:
    for name in argv if argv is not None else sys.argv[1:]:
        path = Path(name)
        path.write_text(migrate(path.read_text()))
        print(f"migrated {path}")
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
