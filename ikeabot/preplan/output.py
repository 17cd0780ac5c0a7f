"""Writing the preplanner's results: assembly.json, blueprint.abpl, assembly.png."""
from __future__ import annotations

import json
import re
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


def write_outputs(out_dir, kit, result, rest, blueprint_text, render=True) -> dict:
    from .render import render_assembly
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    asm = result.best
    data = assembly_dict(kit, asm, -asm.cost, result.time_s, {
        "plausible_assemblies": result.plausible,
        "search_nodes": result.nodes,
        "search_complete": result.complete,
        "rest_up": [round(float(x), 6) + 0.0 for x in rest.up],
        "reorientation": rest.reorientation,
    })
    (out_dir / "assembly.json").write_text(dumps(data))
    (out_dir / "blueprint.abpl").write_text(blueprint_text)
    if render:
        render_assembly(kit, asm, out_dir / "assembly.png", rest.transform)
    return data


def check_blueprint(path) -> list[str] | None:
    """Compile a written blueprint with the ABPL compiler's public driver API;
    the error lines, or None when the compiler is not available."""
    try:
        from abpl.driver import Severity, compile_paths
    except ImportError:
        return None
    result = compile_paths([str(path)])
    out = []
    for d in result.diagnostics:
        if d.severity == Severity.ERROR:
            j = d.to_json()
            span = (j.get("primary") or {}).get("span") or {}
            out.append(f"{span.get('file', path)}:{span.get('line', '?')}:{span.get('column', '?')}: "
                       f"{j.get('code', '')} {j.get('message', '')}")
    return out
