"""The ikeabot command line, end to end (subprocess)."""
import json
import subprocess

import pytest
from PIL import Image

from clis import IKEABOT, PYTHON
from preplan_helpers import EXAMPLES, IKEA, THICK, abplc_check, needs_ikea



def run(*args):
    return subprocess.run([*IKEABOT, *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope="module")
def lack_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("lack")
    p = run("preplan", EXAMPLES / "lack_table" / "parts.yaml", "-o", out)
    assert p.returncode == 0, p.stderr
    return out, p


def test_preplan_writes_the_three_outputs(lack_out):
    out, p = lack_out
    data = json.loads((out / "assembly.json").read_text())
    assert set(data) >= {"parts", "matings", "score", "time_s"}
    assert len(data["parts"]) == 5 and len(data["matings"]) == 4
    for part in data["parts"].values():
        assert set(part) == {"type", "pose", "center"}
    text = (out / "blueprint.abpl").read_text()
    assert text.count("import assembly;") == 1
    img = Image.open(out / "assembly.png")
    assert img.size == (900, 700)
    assert len(img.convert("RGB").getcolors(maxcolors=1 << 20)) > 20       # something was drawn
    assert "preplan: 5 parts, 4 matings" in p.stderr


def test_preplan_blueprint_compiles(lack_out):
    out, _ = lack_out
    c = abplc_check(out / "blueprint.abpl")
    assert c.returncode == 0, c.stdout + c.stderr


def test_malformed_spec_exit_1_one_line_per_problem(tmp_path):
    spec = tmp_path / "parts.yaml"
    spec.write_text("parts: {leg: 2}\nleg: {box: [1, 2], center: [0, 0], holes: [{diameter: x}]}\n")
    p = run("preplan", spec, "-o", tmp_path / "out")
    assert p.returncode == 1
    lines = p.stderr.strip().splitlines()
    assert len(lines) >= 4 and all(l.startswith(f"error: {spec}: part 'leg'") for l in lines)
    assert "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists()


def test_infeasible_spec_exit_1_names_unfilled_holes(tmp_path):
    spec = tmp_path / "parts.yaml"
    spec.write_text((EXAMPLES / "lack_table" / "parts.yaml").read_text().replace("leg: 4}", "leg: 3}"))
    for f in ("table_top.xml", "leg.xml"):
        (tmp_path / f).write_bytes((EXAMPLES / "lack_table" / f).read_bytes())
    p = run("preplan", spec, "-o", tmp_path / "out")
    assert p.returncode == 1
    assert "unfilled hole: part 'table_top'" in p.stderr and "Traceback" not in p.stderr


def test_missing_spec_file_and_bad_param(tmp_path):
    p = run("preplan", tmp_path / "nope.yaml", "-o", tmp_path / "out")
    assert p.returncode == 1 and "cannot read the specification" in p.stderr
    p = run("preplan", EXAMPLES / "lack_table" / "parts.yaml", "-o", tmp_path / "o", "--param", "bogus=1")
    assert p.returncode == 1 and "--param 'bogus=1'" in p.stderr


def test_param_override_changes_the_search(tmp_path):
    p = run("preplan", EXAMPLES / "lack_table" / "parts.yaml", "-o", tmp_path, "-q", "--no-render",
            "--param", "w_mating=0.5")
    assert p.returncode == 0 and p.stderr == ""
    data = json.loads((tmp_path / "assembly.json").read_text())
    assert data["score"] < -2.0          # four matings at 0.5 each
    assert not (tmp_path / "assembly.png").exists()


def test_python_dash_m_ikeabot():
    p = subprocess.run([PYTHON, "-m", "ikeabot", "--help"], capture_output=True, text=True)
    assert p.returncode == 0 and "preplan" in p.stdout and "import-ikea-env" in p.stdout


@needs_ikea
def test_import_ikea_env_then_preplan(tmp_path):
    spec = tmp_path / "lack.yaml"
    p = run("import-ikea-env", IKEA / "table_lack_0825.xml", "-o", spec)
    assert p.returncode == 0, p.stderr
    q = run("preplan", spec, "-o", tmp_path / "out", "-q")
    assert q.returncode == 0, q.stderr
    data = json.loads((tmp_path / "out" / "assembly.json").read_text())
    assert sorted(v["type"] for v in data["parts"].values()) == ["leg"] * 4 + ["table"]


def test_import_ikea_env_bad_model(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text("<notmujoco/>")
    p = run("import-ikea-env", bad, "-o", tmp_path / "x.yaml")
    assert p.returncode == 1 and "expected a <mujoco> model" in p.stderr


def test_preplan_check_flag_compiles_through_the_driver(tmp_path):
    p = run("preplan", EXAMPLES / "bench" / "parts.yaml", "-o", tmp_path, "--no-render", "--check")
    assert p.returncode == 0, p.stderr
    assert "blueprint compiles (abpl.driver)" in p.stderr


def test_a_screw_no_build_can_drive_is_an_error_naming_it(tmp_path):
    (tmp_path / "k.yaml").write_text(THICK)
    p = run("preplan", tmp_path / "k.yaml", "-o", tmp_path / "out", "--no-render")
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr
    assert "no build can drive every fastener: the screw joining base hole" in p.stderr
    assert not (tmp_path / "out" / "blueprint.abpl").exists()


def test_assemble_stops_at_preplan_on_a_screw_no_build_can_drive(tmp_path):
    (tmp_path / "k.yaml").write_text(THICK)
    p = run("assemble", tmp_path / "k.yaml", "-o", tmp_path / "out", "--until", "blueprint", "-q")
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr and "internal error" not in p.stderr
    assert "stage preplan" in p.stderr and "no build can drive every fastener" in p.stderr
