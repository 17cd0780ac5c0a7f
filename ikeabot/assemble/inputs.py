"""Reading a stage's inputs: the files earlier stages wrote, the user's part specification and team file,
ABPL programs, and the preplanner's assembly read back from assembly.json. Each problem becomes a
`StageError` naming the stage, the file and the cause."""
from __future__ import annotations

import json
from pathlib import Path

from .model import PRODUCES, Inputs, StageError


def need(inp: Inputs, name: str, stage: str) -> Path:
    """An artefact of an earlier stage that `stage` reads."""
    path = inp.out / name
    if not path.is_file():
        writer = next((s for s, files in PRODUCES.items() if name in files), "an earlier stage")
        raise StageError(stage, path, f"missing (written by the {writer} stage; run from it, or without --from)")
    return path


def read_json(path: Path, stage: str) -> dict:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise StageError(stage, path, f"cannot read it: {exc.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise StageError(stage, path, f"not JSON: {exc}") from None
    if not isinstance(data, dict):
        raise StageError(stage, path, "expected a JSON object")
    return data


def compile_program(paths, stage: str):
    """The compiled program of the files, or a StageError with the first errors (file:line:col: code message)."""
    from abpl.driver import compile_paths

    for p in paths:
        if not Path(p).is_file():
            raise StageError(stage, p, "no such file")
    result = compile_paths([str(p) for p in paths])
    if not result.ok or result.program is None:
        lines = []
        for d in result.errors[:5]:
            span = d.to_json()["primary"]["span"]
            lines.append(f"{span.get('file')}:{span.get('line')}:{span.get('column')}: "
                         f"error[{d.code.code}]: {d.message}")
        first = result.errors[0].to_json()["primary"]["span"].get("file") if result.errors else paths[-1]
        raise StageError(stage, first, lines or ["the compiler produced no program"])
    warnings = tuple(f"{d.code.code}: {d.message}" for d in result.diagnostics if d not in result.errors)
    return result.program, warnings


def load_kit(spec: Path, stage: str):
    from ikeabot.preplan.errors import SpecError
    from ikeabot.preplan.spec import load_kit as load

    try:
        return load(spec)
    except SpecError as exc:
        raise StageError(stage, spec, exc.problems) from None


def load_team(path: Path, stage: str):
    """The team file (ikeabot.dispatch.team); its TeamError already says `file: field: problem`."""
    from ikeabot.dispatch.team import TeamError, load_team as load

    try:
        return load(path)
    except TeamError as exc:
        raise StageError(stage, path, str(exc)) from None


def assembly_from_json(kit, data: dict, path: Path, stage: str = "blueprint"):
    """The preplanner's Assembly rebuilt from assembly.json (what the blueprint generator reads:
    the parts with their types and poses, base first, and the matings in the order they were made)."""
    import numpy as np

    from ikeabot.preplan.search import Assembly, Mating, Placed

    def bad(where: str, what: str):
        raise StageError(stage, path, f"{where}: {what}")

    parts, matings = data.get("parts"), data.get("matings")
    if not isinstance(parts, dict) or not parts:
        bad("parts", "expected a mapping of part instances")
    if not isinstance(matings, list):
        bad("matings", "expected a list")
    instances = dict(kit.instances)
    placed = {}
    for name, p in parts.items():
        if not isinstance(p, dict) or "type" not in p or "pose" not in p:
            bad(f"parts.{name}", "expected {type, pose}")
        if instances.get(name) != p["type"]:
            bad(f"parts.{name}", f"not an instance of type {p['type']!r} in the part specification")
        try:
            pose = np.asarray(p["pose"], dtype=float)
        except (TypeError, ValueError):
            pose = None
        if pose is None or pose.shape != (4, 4):
            bad(f"parts.{name}.pose", "expected a 4x4 matrix")
        placed[name] = Placed(name, p["type"], pose, b"")
    made = []
    for k, m in enumerate(matings):
        try:
            a, b = (str(m["a"][0]), int(m["a"][1])), (str(m["b"][0]), int(m["b"][1]))
        except (KeyError, IndexError, TypeError, ValueError):
            bad(f"matings[{k}]", "expected {a: [instance, hole], b: [instance, hole]}")
        for inst, hole in (a, b):
            if inst not in placed:
                bad(f"matings[{k}]", f"unknown part {inst!r}")
            if not 0 <= hole < len(kit.part(placed[inst].type).holes):
                bad(f"matings[{k}]", f"{inst} has no hole {hole}")
        made.append(Mating(a, b, m.get("fastener"), 0.0, 0.0))
    if not made:
        bad("matings", "no matings: nothing is assembled")
    order = [made[0].a[0]]  # the base is the part the first mating joins to
    for m in made:
        if m.b[0] not in order:
            order.append(m.b[0])
    order += sorted(set(placed) - set(order))
    return Assembly(tuple(placed[n] for n in order), tuple(made), (), (), -float(data.get("score", 0.0)))
