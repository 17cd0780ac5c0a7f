"""Writing the preplanner's results: assembly.json, blueprint.abpl, assembly.png."""
from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path

from ..geometry.transforms import apply_points


def assembly_dict(kit, asm, score: float, time_s: float, extra=None) -> dict:
    parts = {}
    for p in sorted(asm.placed, key=lambda p: p.instance):
        center = apply_points(p.pose, kit.part(p.type).center[None])[0]
        parts[p.instance] = {
            "type": p.type,
            "pose": [[round(float(x), 9) + 0.0 for x in row] for row in p.pose],
            "center": [round(float(x), 9) + 0.0 for x in center],
        }
    matings = [{"a": [m.a[0], m.a[1]], "b": [m.b[0], m.b[1]], "fastener": m.fastener}
               for m in asm.matings]
    out = {"parts": parts, "matings": matings, "score": round(float(score), 9), "time_s": round(time_s, 4)}
    if extra:
        out.update(extra)
    return out


def dumps(data) -> str:
    """JSON with each innermost list of numbers on one line."""
    text = json.dumps(data, indent=2)
    return re.sub(r"\[\s*([-0-9.eE+,\s]+?)\s*\]",
                  lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text) + "\n"


OUTPUT_NAMES = ("blueprint.abpl", "assembly.json", "assembly.png")


class OutputError(Exception):
    """The outputs cannot be written; the message says where and why (nothing was written)."""


def _vec(v) -> list:
    return [round(float(x), 6) + 0.0 for x in v]


def assembly_data(kit, result, build) -> dict:
    """The content of assembly.json for a search result and its build (ikeabot.preplan.build):
    poses in the build frame (the base part as it lies during the build, z up)."""
    asm = build.placed_in_build_frame(result.best)
    extra = {
        "plausible_assemblies": result.plausible,
        "search_nodes": result.nodes,
        "search_complete": result.complete,
        "rest_up": _vec(build.rest_up),
        "reorientation": build.reorientation,
        "build": {"base_up": _vec(build.up),
                  "after_reorientation": sorted(i for i, p in build.phase.items() if p == 2),
                  "feasible": build.feasible},
    }
    fastened = [{"a": list(m.a), "b": list(m.b)} for k, m in enumerate(asm.matings)
                if build.phase_of_mating(k, m) == 2
                and build.phase.get(m.a[0], 1) == 1 and build.phase.get(m.b[0], 1) == 1]
    if fastened:   # matings between parts attached before the re-orientation, made after it
        extra["build"]["fastened_after_reorientation"] = fastened
    if not build.feasible:
        extra["build"]["reason"] = build.reason
    return assembly_dict(kit, asm, -asm.cost, result.time_s, extra)


def write_outputs(out_dir, kit, result, build, blueprint_text, render=True) -> dict:
    """Write blueprint.abpl, assembly.json and (with ``render``) assembly.png into
    ``out_dir`` (created if missing), all or nothing: each is written to a temporary name
    in ``out_dir`` first, and renamed only once every one has been written.
    Raises :class:`OutputError` (nothing written, nothing left behind)."""
    from .render import render_assembly
    out_dir = Path(out_dir)
    asm = build.placed_in_build_frame(result.best)
    data = assembly_data(kit, result, build)
    writers = {"assembly.json": lambda p: p.write_text(dumps(data), encoding="utf-8"),
               "blueprint.abpl": lambda p: p.write_text(blueprint_text, encoding="utf-8")}
    if render:
        writers["assembly.png"] = lambda p: render_assembly(kit, asm, p, build.rest_transform)
    write_all(out_dir, writers)
    return data


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output_dir(out_dir: Path, names) -> None:
    """OutputError if the outputs ``names`` clearly cannot be written into ``out_dir``
    (checked before the work that produces them; writing may still fail, see write_all)."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"-o {out_dir}: exists and is not a directory")
    for name in names:
        if (out_dir / name).is_dir():
            raise OutputError(f"-o {out_dir}: the output {name} cannot be written: "
                              f"{out_dir / name} is a directory")
    existing = out_dir
    while not existing.exists() and existing.parent != existing:
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"-o {out_dir}: cannot create the directory: {existing} is not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(f"-o {out_dir}: cannot write into {existing}: permission denied")


def write_all(out_dir: Path, writers: dict) -> None:
    """``writers``: output name -> function writing that file at a given path."""
    check_output_dir(out_dir, writers)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"-o {out_dir}: cannot create the directory: {exc.strerror or exc}") from None
    temporary: dict[str, Path] = {}
    try:
        for name, write in writers.items():
            try:
                fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=f"-{name}", dir=out_dir)  # keeps the extension
            except OSError as exc:
                raise OutputError(f"-o {out_dir}: cannot write into the directory: {exc.strerror or exc}") from None
            os.close(fd)
            temporary[name] = Path(tmp)
            os.chmod(tmp, 0o666 & ~_umask())  # as open() would create it (mkstemp makes it private)
            try:
                write(Path(tmp))
            except OSError as exc:
                raise OutputError(f"-o {out_dir}: cannot write {name}: {exc.strerror or exc}") from None
        for name, tmp in temporary.items():
            try:
                os.replace(tmp, out_dir / name)
            except OSError as exc:
                raise OutputError(f"-o {out_dir}: cannot write {name}: {exc.strerror or exc}") from None
    finally:
        for tmp in temporary.values():
            if tmp.exists():
                tmp.unlink()


def check_blueprint(path) -> list[str]:
    """Compile a written blueprint with the ABPL compiler's public driver API; the error lines."""
    from abpl.driver import Severity, compile_paths

    result = compile_paths([str(path)])
    out = []
    for d in result.diagnostics:
        if d.severity == Severity.ERROR:
            j = d.to_json()
            span = (j.get("primary") or {}).get("span") or {}
            out.append(f"{span.get('file', path)}:{span.get('line', '?')}:{span.get('column', '?')}: "
                       f"{j.get('code', '')} {j.get('message', '')}")
    return out
