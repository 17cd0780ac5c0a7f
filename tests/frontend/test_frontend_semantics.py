"""Semantic analysis: objects and initial state, schemas with symbolic indices, recipes, the symbol index."""

from __future__ import annotations

import pytest

from abpl.diagnostics.suggest import closest, edit_distance
from abpl.driver import compile_paths, compile_text
from abpl.ir.model import Const, PropTerm, Root

from .helpers import EXAMPLES, ROOT


@pytest.fixture(scope="module")
def lack():
    result = compile_paths([str(EXAMPLES / "blueprint.abpl"), str(EXAMPLES / "recipe.abpl")], analyse=False)
    assert result.ok, result.diagnostics
    return result.program


def _program(text: str):
    result = compile_text(text, "t.abpl")
    assert result.ok, [d.message for d in result.diagnostics]
    return result.program


def test_lack_objects_in_declaration_order(lack):
    paths = [o.path for o in lack.objects]
    assert paths[:3] == ["", "table_top", "table_top.hole[0]"]
    assert len(lack.objects) == 18  # the world, the top and 4 holes, 4 legs with a hole each, 2 robots with an arm each
    assert "leg[3].hole" in paths and "robot[1].arm" in paths
    leg = lack.objects[lack.object_by_path("leg[2]")]
    assert leg.type == "Leg" and leg.group == (0, "leg", 2)


def test_lack_initial_state(lack):
    init = {v.name: v.initial for v in lack.variables}
    assert init["table_top.upside_down"] is True
    assert init["robot[0].arm.holding"] is None and init["leg[1].hole.attached_to"] is None
    assert len(lack.variables) == 11


def test_symbolic_indices_and_distinct_members(lack):
    flip = lack.action("flip_table")
    assert sorted(s.text for s in flip.symbols) == [f"table_top.hole[{i}]" for i in range(4)]
    # robot[0..1]: 1 pair, leg[0..3]: 6 pairs, the four holes: 6 pairs
    assert len(flip.distinct) == 13
    attach = lack.action("attach_leg_to_top")
    (hole,) = attach.symbols
    assert hole.text == "table_top.hole[0]" and hole.owner.root == Root.param(2)
    # the same index is the same member everywhere in the action
    pre_terms = [c.left for c in attach.pre]
    assert isinstance(pre_terms[1], PropTerm) and pre_terms[1].obj.root == Root.symbol(hole.id)
    assert isinstance(attach.pre[1].right, Const) and attach.pre[1].right.value is None


def test_recipe_steps_bind_concrete_objects(lack):
    assert len(lack.steps) == 9
    first = lack.steps[0]
    assert first.action == "pick_up_leg" and first.text == "pick_up_leg(robot[0], leg[1])"
    binding = dict(first.binding)
    assert lack.objects[binding[Root.param(0)]].path == "robot[0]"
    assert lack.objects[binding[Root.param(1)]].path == "leg[1]"
    flip = lack.steps[-1]
    assert [(i, len(members)) for i, members in flip.choices] == [(0, 2), (1, 4)]


def test_initial_state_precedence():
    program = _program("""
type Bolt { property(bool) tight = False; }
type Plate {
  group bolt(Bolt) [3] { tight = True; }
  bolt[2].tight = False;
}
group plate(Plate) [2] { bolt[0].tight = False; }
plate[1].bolt[1].tight = False;
""")
    init = {v.name: v.initial for v in program.variables}
    assert init == {
        "plate[0].bolt[0].tight": False, "plate[0].bolt[1].tight": True, "plate[0].bolt[2].tight": False,
        "plate[1].bolt[0].tight": False, "plate[1].bolt[1].tight": False, "plate[1].bolt[2].tight": False,
    }


def test_object_defaults_and_references_resolve_per_object():
    program = _program("""
type Spot { property(Object) attached_to = None; }
type Leg { object hole(Spot) {} property(Spot) target = hole; }
group leg(Leg) [2] {}
leg[1].hole.attached_to = leg[0].hole;
""")
    init = {v.name: v.initial for v in program.variables}
    path = {o.id: o.path for o in program.objects}
    assert path[init["leg[0].target"]] == "leg[0].hole" and path[init["leg[1].target"]] == "leg[1].hole"
    assert path[init["leg[1].hole.attached_to"]] == "leg[0].hole"


def test_subtypes_in_parameters_steps_and_properties():
    program = _program("""
type Part {}
type Leg : Part { property(bool) on = False; }
type Arm { property(Part) holding = None; }
object arm(Arm) {}
object leg(Leg) {}
arm.holding = leg;
action take(a(Arm), p(Part)) { post { a.holding = p; } }
step take(arm, leg);
""")
    assert program.is_subtype("Leg", "Part") and not program.is_subtype("Part", "Leg")
    assert len(program.steps) == 1


def test_inline_types_extend_for_one_object():
    program = _program("""
type Spot { property(Object) attached_to = None; }
object hole(Spot) { property(bool) glued = False; }
object other(Spot) {}
""")
    hole = program.objects[program.object_by_path("hole")]
    other = program.objects[program.object_by_path("other")]
    assert hole.type != "Spot" and program.is_subtype(hole.type, "Spot")
    assert set(hole.properties) == {"attached_to", "glued"} and other.properties == ("attached_to",)


def test_unknown_type_is_reported_once():
    result = compile_text("""
type Robot { property(bool) busy = False; }
object r(Robt) { busy = True; }
action a(x(Robt)) { pre { x.busy == False; x.arm.y == None; } post { x.busy = True; } }
step a(r);
""", "t.abpl")
    assert [(d.code.code, d.span.line) for d in result.diagnostics] == [("E0101", 3), ("E0101", 4)]
    assert all(d.help == "did you mean `Robot`?" for d in result.diagnostics)


def test_syntax_errors_hold_back_semantic_echoes():
    # `arm` is lost to the syntax error; `no member arm` would only echo it
    result = compile_text("""
type Robot { object arm [ property(Object) holding = None; } }
action a(r(Robot)) { pre { r.arm.holding == None; } }
""", "t.abpl")
    assert {d.code.code[:3] for d in result.diagnostics} == {"E00"}
    assert result.program is not None  # still built, for the language server


def test_symbol_index_links_uses_to_declarations():
    result = compile_paths([str(EXAMPLES / "blueprint.abpl")], analyse=False)
    text = (EXAMPLES / "blueprint.abpl").read_text(encoding="utf-8")
    use = text.index("holding == None")
    decl = result.index.at(str(EXAMPLES / "blueprint.abpl"), use + 2)
    assert decl is not None and decl.kind == "property" and decl.name == "holding"
    assert decl.span.line == 3
    refs = result.index.references(decl)
    assert len(refs) >= 4 and all(text[r.start:r.end] == "holding" for r in refs)


def test_edit_distance_and_suggestions():
    assert edit_distance("stpe", "step") == 1  # a transposition
    assert edit_distance("holdng", "holding") == 1
    assert edit_distance("abc", "xyz") == 3
    assert closest("stpe", ["step", "type", "goal"]) == "step"
    assert closest("holdng", ["holding", "hole"]) == "holding"
    assert closest("tabletop", ["TableTop", "Leg"]) == "TableTop"
    assert closest("attach_leg", ["attach_leg_to_top", "pick_up_leg"]) == "attach_leg_to_top"
    assert closest("zzz", ["holding", "step"]) is None
    assert closest("leg", []) is None


def test_stdlib_compiles_alone():
    result = compile_paths([str(ROOT / "stdlib" / "assembly.abpl")], analyse=False)
    assert result.ok, result.diagnostics


def test_inline_types_never_replace_declared_types():
    # a top-level `object arm { … }` has a type of its own, which is not the declared `arm`
    program = _program("""
type arm { property(bool) up = False; }
object arm { property(bool) down = False; }
object z(arm) {}
z.up = True;
type Robot { object hand { property(bool) open = False; } }
object Robot { object hand { property(bool) shut = False; } }
object r(Robot) { hand.open = True; }
""")
    z = program.objects[program.object_by_path("z")]
    arm = program.objects[program.object_by_path("arm")]
    assert z.type == "arm" and z.properties == ("up",)
    assert arm.type != "arm" and arm.properties == ("down",) and program.type(arm.type).anonymous
    assert program.objects[program.object_by_path("r.hand")].type == "Robot.hand"
    assert program.objects[program.object_by_path("r.hand")].properties == ("open",)
    assert program.objects[program.object_by_path("Robot.hand")].properties == ("shut",)
    assert {t.name for t in program.types if not t.anonymous} == {"arm", "Robot"} | {
        t.name for t in program.types if t.name in ("bool", "Object")}
    init = {v.name: v.initial for v in program.variables}
    assert init["z.up"] is True and init["r.hand.open"] is True
