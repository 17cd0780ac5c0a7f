"""`ikeabot preplan` on hostile inputs: every one a clear message naming the file and the
field, exit 1, never a hang, a traceback or an internal error; nothing half-written."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from clis import IKEABOT
from ikeabot import cli

ROOT = Path(__file__).resolve().parents[2]
LACK = ROOT / "examples" / "lack_table"
HANG_S = 120  # far beyond the few seconds these take: reaching it means the command hangs

TOP_HOLES = "\n".join(
    f"           {{ diameter: double_screw, position: [{x}, {y}, 0.050], direction: [0, 0, -1] }},"
    for x, y in ((0.026, 0.026), (0.525, 0.026), (0.026, 0.525), (0.525, 0.525)))
SPEC = f"""parts: {{table_top: 1, leg: 4}}
attach_parts: {{double_screw: 4}}
hole_diameters: [0.006]
attach_diameters: {{double_screw: 0.006}}
table_top: {{
  file: table_top.xml,
  center: [0.28, 0.28, 0.025],
  holes: [
{TOP_HOLES}
         ]
}}
leg: {{
  file: LEG_FILE,
  center: [0.200, 0.025, 0.025],
  holes: [ {{ diameter: double_screw, position: [0.0, 0.025, 0.025], direction: [1, 0, 0] }} ]
}}
"""


@pytest.fixture
def kit_dir(tmp_path):
    for name in ("table_top.xml", "leg.xml"):
        shutil.copy(LACK / name, tmp_path / name)
    return tmp_path


def write_spec(kit_dir: Path, text: str = SPEC, leg_file: str = "leg.xml", name: str = "parts.yaml") -> Path:
    path = kit_dir / name
    path.write_text(text.replace("LEG_FILE", leg_file), encoding="utf-8")
    return path


def preplan(*args, capsys=None):
    """cli.main in process: (exit code, stderr)."""
    code = cli.main(["preplan", *map(str, args), "--no-render", "-q"])
    err = capsys.readouterr().err if capsys is not None else ""
    return code, err


def preplan_process(*args) -> subprocess.CompletedProcess:
    """As a process, for inputs that used to hang (a hang fails the test instead of the suite)."""
    try:
        return subprocess.run([*IKEABOT, "preplan", *map(str, args), "--no-render", "-q"], capture_output=True,
                              text=True, timeout=HANG_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"ikeabot preplan {' '.join(map(str, args))} did not finish in {HANG_S} s")


def assert_user_error(code: int, err: str, *needles: str) -> None:
    assert code == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    for needle in needles:
        assert needle in err, err


def test_the_valid_spec_plans(kit_dir, capsys):
    code, err = preplan(write_spec(kit_dir), "-o", kit_dir / "out", capsys=capsys)
    assert code == 0, err
    assert sorted(p.name for p in (kit_dir / "out").iterdir()) == ["assembly.json", "blueprint.abpl"]


# ------------------------------------------------------------------ the centre and other geometry
def test_centre_outside_the_part_is_reported_not_a_hang(kit_dir):
    spec = write_spec(kit_dir, SPEC.replace("center: [0.28, 0.28, 0.025]", "center: [5.28, 0.28, 0.025]"))
    p = preplan_process(spec, "-o", kit_dir / "out")
    assert_user_error(p.returncode, p.stderr, str(spec), "part 'table_top', field 'center'", "outside the part")
    assert not (kit_dir / "out").exists()


def test_duplicate_key_is_reported_with_its_line_not_a_hang(kit_dir):
    spec = write_spec(kit_dir, SPEC.replace("  center: [0.28, 0.28, 0.025],",
                                            "  center: [0.28, 0.28, 0.025],\n  center: [9, 9, 9],"))
    p = preplan_process(spec, "-o", kit_dir / "out")
    assert_user_error(p.returncode, p.stderr, str(spec), "line 8", "duplicate key 'center'", "line 7")


def test_centre_on_the_surface_of_a_single_part_does_not_hang(kit_dir):
    # the assembly's centre of mass on its hull (a box's corner): trimesh would sample forever
    spec = kit_dir / "one.yaml"
    spec.write_text("parts: {block: 1}\nblock: {box: [0.1, 0.2, 0.3], center: [0, 0, 0], holes: []}\n")
    p = preplan_process(spec, "-o", kit_dir / "out")
    assert p.returncode == 0, p.stderr
    assert (kit_dir / "out" / "blueprint.abpl").is_file()


@pytest.mark.parametrize("new,field", [
    ("box: [0.1, 0, 0.1],", "field 'box'"),
    ("file: table_top.xml, scale: -2,", "field 'scale'"),
    ("file: [1, 2],", "field 'file'"),
])
def test_other_geometric_fields_are_validated(kit_dir, capsys, new, field):
    code, err = preplan(write_spec(kit_dir, SPEC.replace("file: table_top.xml,", new)), "-o", kit_dir / "out",
                        capsys=capsys)
    assert_user_error(code, err, "part 'table_top'", field)


def test_a_shape_with_a_zero_quaternion_is_reported(kit_dir, capsys):
    text = SPEC.replace("file: table_top.xml,", "shapes: [{type: box, size: [0.5, 0.5, 0.05], quat: [0, 0, 0, 0]}],")
    code, err = preplan(write_spec(kit_dir, text), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "part 'table_top', shape 0, field 'quat'")


def test_a_flat_mesh_is_reported(kit_dir, capsys):
    (kit_dir / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    code, err = preplan(write_spec(kit_dir, leg_file="flat.obj"), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "part 'leg', field 'file'", "flat or degenerate")


# ------------------------------------------------------------------ files that cannot be read
def test_binary_yaml(kit_dir, capsys):
    spec = kit_dir / "parts.yaml"
    spec.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe")
    code, err = preplan(spec, "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, str(spec), "line 1", "not UTF-8")


def test_yaml_with_a_nul_byte(kit_dir, capsys):
    spec = kit_dir / "parts.yaml"
    spec.write_bytes(SPEC.replace("LEG_FILE", "leg.xml").encode() + b"\x00junk")
    code, err = preplan(spec, "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, str(spec), "binary data")


def test_latin1_yaml_names_line_and_column(kit_dir, capsys):
    spec = kit_dir / "parts.yaml"
    spec.write_bytes(b"# caf\xe9\n" + SPEC.replace("LEG_FILE", "leg.xml").encode())
    code, err = preplan(spec, "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, str(spec), "line 1, column 6", "0xe9")


def test_yaml_with_a_byte_order_mark_is_read(kit_dir, capsys):
    spec = kit_dir / "parts.yaml"
    spec.write_bytes(b"\xef\xbb\xbf" + SPEC.replace("LEG_FILE", "leg.xml").encode())
    code, err = preplan(spec, "-o", kit_dir / "out", capsys=capsys)
    assert code == 0, err


def test_spec_that_is_a_directory(kit_dir, capsys):
    code, err = preplan(kit_dir, "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, str(kit_dir), "directory")


def _binary_stl(triangles: int) -> bytes:
    return b"\0" * 80 + triangles.to_bytes(4, "little") + b"\0" * (50 * triangles)


@pytest.mark.parametrize("name,data,needle", [
    ("truncated.stl", _binary_stl(12)[:-70], "truncated binary STL"),
    ("garbage.stl", b"solid x\xff\xfe\x80" * 40, "corrupt or truncated"),
    ("empty.stl", b"", "empty"),
    ("ascii.stl", b"solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n", "no triangles"),
    ("binary.obj", b"\x00\x01\x02v 1 2 3", "corrupt OBJ"),
    ("broken.ply", b"ply\nformat ascii 1.0\nelement vertex 3\n", "PLY"),
])
def test_corrupt_meshes(kit_dir, capsys, name, data, needle):
    (kit_dir / name).write_bytes(data)
    code, err = preplan(write_spec(kit_dir, leg_file=name), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "part 'leg', field 'file'", name, needle)
    assert "charset_normalizer" not in err and "No module named" not in err


def test_mesh_path_that_is_a_directory(kit_dir, capsys):
    (kit_dir / "legs.stl").mkdir()
    code, err = preplan(write_spec(kit_dir, leg_file="legs.stl"), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "part 'leg', field 'file'", "legs.stl", "is a directory")


def test_unreadable_mesh(kit_dir, capsys):
    # /proc/self/mem reads fail (EIO) even for root, for whom a chmod 000 file is readable
    target = Path("/proc/self/mem")  # a regular file to stat, whose reads fail
    if not target.exists():
        pytest.skip("needs /proc")
    (kit_dir / "leg.stl").symlink_to(target)
    code, err = preplan(write_spec(kit_dir, leg_file="leg.stl"), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "part 'leg', field 'file'", "leg.stl", "cannot read the file")


@pytest.mark.parametrize("holes", ["holes: []", None])
def test_part_with_no_holes(kit_dir, capsys, holes):
    leg_holes = "  holes: [ { diameter: double_screw, position: [0.0, 0.025, 0.025], direction: [1, 0, 0] } ]\n"
    text = SPEC.replace(leg_holes, f"  {holes}\n" if holes else "").replace("0.025],\n}", "0.025]\n}")
    code, err = preplan(write_spec(kit_dir, text), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "parts.yaml", "part 'leg', field 'holes'", "no holes")


# ------------------------------------------------------------------ outputs
def test_output_name_taken_by_a_directory_writes_nothing(kit_dir, capsys):
    out = kit_dir / "out"
    (out / "assembly.json").mkdir(parents=True)
    code, err = preplan(write_spec(kit_dir), "-o", out, capsys=capsys)
    assert_user_error(code, err, "assembly.json", "is a directory", "nothing was written")
    assert sorted(p.name for p in out.iterdir()) == ["assembly.json"]


def test_output_under_a_file_is_reported(kit_dir, capsys):
    (kit_dir / "plain").write_text("x")
    code, err = preplan(write_spec(kit_dir), "-o", kit_dir / "plain" / "out", capsys=capsys)
    assert_user_error(code, err, "plain", "not a directory")


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a read-only directory")
def test_output_directory_not_writable(kit_dir, capsys):
    out = kit_dir / "ro"
    out.mkdir()
    out.chmod(0o500)
    try:
        code, err = preplan(write_spec(kit_dir), "-o", out, capsys=capsys)
    finally:
        out.chmod(0o700)
    assert_user_error(code, err, str(out))
    assert list(out.iterdir()) == []


def test_a_failing_write_leaves_nothing_half_written(kit_dir, capsys, monkeypatch):
    from ikeabot.preplan import output

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(output, "dumps", lambda data: fail())
    out = kit_dir / "out"
    code, err = preplan(write_spec(kit_dir), "-o", out, capsys=capsys)
    assert_user_error(code, err, "No space left on device", "nothing was written")
    assert list(out.iterdir()) == []  # neither the blueprint nor a temporary file


# ------------------------------------------------------------------ --param
def test_param_suggests_the_nearest_name(kit_dir, capsys):
    code, err = preplan(write_spec(kit_dir), "-o", kit_dir / "out", "--param", "time_limt_s=5", capsys=capsys)
    assert_user_error(code, err, "did you mean 'time_limit_s'?")


@pytest.mark.parametrize("item", ["time_limit_s=-1", "time_limit_s=0", "max_nodes=x", "time_limit_s=nan",
                                  "first_valid_orientation=maybe", "w_position"])
def test_param_values_are_validated(kit_dir, capsys, item):
    code, err = preplan(write_spec(kit_dir), "-o", kit_dir / "out", "--param", item, capsys=capsys)
    assert_user_error(code, err, f"--param {item!r}")


def test_the_whole_run_is_bounded_by_the_time_limit(kit_dir, capsys, monkeypatch):
    # a geometric computation that never returns (as the stable poses did) is stopped
    import time

    from ikeabot.preplan import stable

    monkeypatch.setattr(cli, "POST_SEARCH_S", 0.5)
    monkeypatch.setattr(stable, "resting_pose", lambda kit, asm: time.sleep(600))
    code, err = preplan(write_spec(kit_dir), "-o", kit_dir / "out", "--param", "time_limit_s=0.5", capsys=capsys)
    assert_user_error(code, err, "time limit", "nothing was written")
    assert not (kit_dir / "out" / "blueprint.abpl").exists()


def test_mesh_that_is_a_device(kit_dir, capsys):
    (kit_dir / "zero.stl").symlink_to("/dev/zero")
    code, err = preplan(write_spec(kit_dir, leg_file="zero.stl"), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "part 'leg', field 'file'", "not a regular file")


def test_spec_that_is_dev_zero_is_refused_at_its_size_limit(kit_dir, capsys):
    code, err = preplan("/dev/zero", "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "/dev/zero")


@pytest.mark.parametrize("direction", ["[1e308, 0, -1]", "[0, 1e+308, -1]", "[true, 0, 0]"])
def test_a_direction_too_large_to_normalise_is_reported(kit_dir, capsys, direction):
    text = SPEC.replace("direction: [1, 0, 0]", f"direction: {direction}")
    code, err = preplan(write_spec(kit_dir, text), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "part 'leg', hole 0, field 'direction'")


def test_a_fastener_named_by_a_number_is_reported(kit_dir, capsys):
    # names of mixed kinds (7 and 'double_screw') used to crash the did-you-mean search
    text = SPEC.replace("attach_diameters: {double_screw: 0.006}", "attach_diameters: {double_screw: 0.006, dbl: 0.1}")
    text = text.replace("attach_parts: {double_screw: 4}", "attach_parts: {double_screw: 4, 7: 1}")
    code, err = preplan(write_spec(kit_dir, text), "-o", kit_dir / "out", capsys=capsys)
    assert_user_error(code, err, "attach_diameters.dbl", "not listed in 'attach_parts'")
