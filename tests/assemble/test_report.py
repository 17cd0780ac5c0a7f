"""The report's parts: self-contained, ABPL coloured with the compiler's tokens, the plan graph."""
from __future__ import annotations

import html
import json
import re

import pytest

from ikeabot.assemble.graphs import plan_svg
from ikeabot.assemble.highlight import highlight_html, token_spans

from .helpers import LACK, assemble


def test_report_is_self_contained(lack_run):
    out, _ = lack_run
    text = (out / "report.html").read_text()
    sources = re.findall(r"""\ssrc=['"]([^'"]*)""", text)
    assert sources and all(s.startswith("data:") for s in sources)
    assert "<link" not in text and "@import" not in text
    assert set(re.findall(r"url\((.)", text)) <= {"#"}  # only references inside the page (SVG markers)
    assert text.count("<img") >= 2  # the assembly picture and the Gantt chart
    for section in ("Assembly (preplanner)", "Blueprint", "Plan (partial order)", "Schedule (dispatcher)",
                    "Simulation (MuJoCo)", "Checks", "Time per stage"):
        assert section in text, section


def test_blueprint_colouring_keeps_the_text(lack_run):
    out, _ = lack_run
    path = out / "blueprint.abpl"
    coloured = highlight_html([path], path)
    assert html.unescape(re.sub(r"<[^>]+>", "", coloured)) == path.read_text()
    kinds = {k for _, _, _, k, _ in token_spans([path], path)}
    assert {"keyword", "type", "property", "variable", "function", "comment"} <= kinds
    assert '<span class="tok-keyword">action</span>' in coloured
    assert '<span class="tok-type mod-defaultLibrary">AttachmentSpot</span>' in coloured


def test_recipe_colouring_resolves_names_against_the_blueprint(lack_run):
    out, _ = lack_run
    coloured = highlight_html([out / "blueprint.abpl", out / "recipe.abpl"], out / "recipe.abpl")
    assert '<span class="tok-label mod-declaration">s1</span>' in coloured
    assert re.search(r'<span class="tok-function[^"]*">pick_up_\w+</span>', coloured)


def test_plan_graph_draws_every_step_and_the_reduced_order():
    steps = ["a(x)", "b(x)", "c(y)", "d(x, y)"]
    svg = plan_svg(steps, [(1, 2), (1, 3), (2, 4), (3, 4), (1, 4)])  # 1 -> 4 is implied: not drawn
    assert svg.count("<g class='step'>") == 4 and svg.count("marker-end") == 4
    y = {int(m.group(1)): float(m.group(2)) for m in re.finditer(r"<title>s(\d+):.*?<rect x='[\d.]+' y='([\d.]+)'", svg)}
    assert y[1] < y[2] == y[3] < y[4]  # layers by the longest chain before a step
    with pytest.raises(ValueError):
        plan_svg(steps[:2], [(1, 2), (2, 1)])


def test_blueprint_stage_rebuilds_the_preplanners_blueprint(lack_run, tmp_path):
    """The blueprint stage reads assembly.json back; it writes what `ikeabot preplan` writes directly."""
    from ikeabot.cli import main

    out, _ = lack_run
    assert main(["preplan", str(LACK), "-o", str(tmp_path), "-q", "--no-render"]) == 0
    assert (tmp_path / "blueprint.abpl").read_text() == (out / "blueprint.abpl").read_text()
    assert json.loads((tmp_path / "assembly.json").read_text())["matings"] == \
        json.loads((out / "assembly.json").read_text())["matings"]


def test_report_of_a_partial_run(tmp_path):
    run = assemble(LACK, "-o", tmp_path, "--until", "compile", "-q")
    assert run.code == 0, run.err
    text = (tmp_path / "report.html").read_text()
    assert "Blueprint" in text and "Plan (partial order)" not in text
    assert "not run: plan, dispatch, simulate" in text
