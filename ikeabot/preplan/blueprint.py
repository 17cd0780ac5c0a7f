"""Blueprint generation: the best assembly as an ABPL program in the style of
the paper's Listing 2, on top of ``stdlib/assembly.abpl``.

What is emitted:
- one type per part (extending ``Part``) with its holes as groups of
  ``AttachmentSpot`` - one group per class of holes (holes that mate with the
  same kinds of part), a single hole as a plain sub-object;
- the part objects and groups (the base part starts installed), the robots;
- ``pick_up_<part>`` (delivery robots), ``hand_off`` (stdlib),
  ``attach_<part>_to_<other>`` per kind of mating by which a part joins,
  ``fasten_<part>_to_<other>`` for further matings between installed parts
  (both need the assembly robot's Torq tool coupled: stdlib ``undock_tool``),
  and a team re-orientation action (``flip_<base>``) when the assembly's
  stable resting pose differs from how it stands during the build
  (ikeabot.preplan.build: every attach before it requires the base part's
  property still True, every attach the build leaves for after it False; the
  robots grip with their grippers: the flip docks their Torq tools, so its
  effects set ``tool_coupled`` False; a separate ``dock_tool`` step would
  not stay ordered before it, since the dispatcher relaxes orderings that
  only sequence robot state);
- a goal saying that every mating is made (and the furniture stands right):
  hole to hole in a small kit (Listing 2), every mated hole attached in a
  large one, whose blueprint then keeps the assembly's hole hierarchy
  (ikeabot.preplan.blocks: blocks as nested groups, connectors' references;
  ikeabot.preplan.links: the conditions and effects of each attach and
  fasten that keep it), so that only the assembly reaches the goal.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

from .spec import Kit
from .build import Build
from .two_hands import team_placed
from .screws import mating_verbs
from .blocks import NONE, Hierarchy, hole_hierarchy
from .links import End, Replay, connector_prop, spot, variants


KEYWORDS = {"type", "object", "group", "property", "action", "pre", "post", "goal", "step", "import",
            "True", "False", "None", "bool", "Object"}
RESERVED_NAMES = {"robot", "delivery_robot", "assembly_robot", "arm", "hand_off", "assembled"}
STDLIB_TYPES = {"Arm", "Robot", "DeliveryRobot", "AssemblyRobot", "AttachmentSpot", "Part", "Fastener"}


def ident(name: str) -> str:
    """An ABPL name for a part: keywords and the blueprint's own names get a suffix."""
    return f"{name}_part" if name in KEYWORDS or name in RESERVED_NAMES else name


EXACT_GOAL_MAX_GROUP = 4
EXACT_GOAL_MAX_MATINGS = 12
"""Goals name every mating hole to hole (Listing 2 style) when no group of
parts is larger than this and there are at most this many matings; larger
kits' goals say every mated hole is attached, which grounds far cheaper."""


def camel(name: str) -> str:
    c = "".join(w[:1].upper() + w[1:] for w in name.split("_") if w) or "Part"
    return c + "Part" if c in STDLIB_TYPES or c in KEYWORDS else c


@dataclass(frozen=True)
class HoleGroup:
    name: str
    holes: tuple[int, ...]

    def ref(self, member: int | None) -> str:
        if len(self.holes) == 1:
            return self.name
        return f"{self.name}[{member}]"


def hole_groups(kit: Kit, asm) -> dict[str, list[HoleGroup]]:
    """Per part type, its holes grouped by the set of part types they mate with."""
    partners: dict[tuple[str, int], set] = {}
    for m in asm.matings:
        ta, tb = asm.type_of(m.a[0]), asm.type_of(m.b[0])
        partners.setdefault((ta, m.a[1]), set()).add(tb)
        partners.setdefault((tb, m.b[1]), set()).add(ta)
    out = {}
    for part in kit.parts:
        classes: OrderedDict[frozenset, list[int]] = OrderedDict()
        for h in part.holes:
            if h.through is not None and h.through < h.index and (part.name, h.index) not in partners:
                continue   # exit end of a pass-through hole: the entry stands for both
            key = frozenset(partners.get((part.name, h.index), set()))
            if h.through is not None and not key:
                key = frozenset(partners.get((part.name, h.through), set()))
            classes.setdefault(key, []).append(h.index)
        groups = []
        for key, idx in classes.items():
            if len(classes) == 1:
                name = "hole"
            else:
                name = ("_".join(sorted(key)) or "spare") + "_hole"
            groups.append(HoleGroup(name, tuple(idx)))
        out[part.name] = groups
    return out


def _hole_ref(groups, hole_index, through_of):
    for g in groups:
        if hole_index in g.holes:
            return g, g.holes.index(hole_index)
        t = through_of(hole_index)
        if t is not None and t in g.holes:
            return g, g.holes.index(t)
    raise KeyError(hole_index)


def _spots_decl(name: str, n: int, type_name: str = "AttachmentSpot") -> str:
    return f"object {name}({type_name}) {{}}" if n == 1 else f"group {name}({type_name}) [{n}] {{}}"


def exact_goal(kit: Kit, asm) -> bool:
    """Whether the goal names every mating hole to hole (small kits, EXACT_GOAL_MAX_*)."""
    return max(p.count for p in kit.parts) <= EXACT_GOAL_MAX_GROUP and len(asm.matings) <= EXACT_GOAL_MAX_MATINGS


def hierarchy(kit: Kit, asm, groups=None) -> Hierarchy:
    """The hole hierarchy the blueprint is written with: the assembly's blocks and connectors
    (ikeabot.preplan.blocks) for a large kit, none for a small one (its exact goal says it all)."""
    if exact_goal(kit, asm):
        return NONE
    groups = hole_groups(kit, asm) if groups is None else groups
    return hole_hierarchy(kit, asm, groups, lambda t, i: written_as(groups[t], i, kit.part(t).holes[i].through
                                                              if i < len(kit.part(t).holes) else None))


def written_as(groups, hole_index, through):
    """(group name, hole number) a hole is written as: a pass-through hole's exit as its entry."""
    for g in groups:
        if hole_index in g.holes:
            return g.name, hole_index
    for g in groups:
        if through in g.holes:
            return g.name, through
    raise KeyError(hole_index)


def block_type(part: str, group: str, part_types=()) -> str:
    """The ABPL type of a block of `part`'s hole group: ``SideBlock``, ``SeatLegBlock`` (``SideBlockSpots``
    when a part type of the kit is called so: `part_types` are the kit's part names)."""
    name = camel(part) + ("" if group == "hole" else camel(group[:-len("_hole")])) + "Block"
    return name + "Spots" if name in {camel(t) for t in part_types} else name


def generate_blueprint(kit: Kit, asm, build: Build, *, spec_name: str = "", score: float | None = None,
                       delivery_robots: int = 1, assembly_robots: int = 1) -> str:
    groups = hole_groups(kit, asm)
    blocks = hierarchy(kit, asm, groups)
    names_of_parts = [p.name for p in kit.parts]
    base_inst = asm.placed[0].instance
    base_type = asm.placed[0].type
    reorient = build.reorientation
    prop = {"flip": "upside_down", "tip": "on_its_side"}.get(reorient)
    base_var = ident(base_type)
    base_count = kit.part(base_type).count

    def through_of(t):
        return lambda i: kit.part(t).holes[i].through

    def hole_of(inst, i):
        t = asm.type_of(inst)
        return _hole_ref(groups[t], i, through_of(t))

    lines = []
    w = lines.append
    w(f"// Blueprint generated by `ikeabot preplan`{' from ' + spec_name if spec_name else ''}.")
    if score is not None:
        w(f"// Best plausible assembly: score {score:.4f}, {len(asm.placed)} parts, {len(asm.matings)} matings.")
    if reorient:
        turn = 'flip it' if reorient == 'flip' else 'stand it upright'
        later = _fastened_after(asm, build)
        then = []
        if build.between:
            then.append(f"attach the {', '.join(_phase_types(asm, build, 2))} parts")
        if later:
            then.append(f"drive the {', '.join(later)} fasteners (they enter by a face on the floor until then)")
        w(f"// The assembly rests tilted {build.tilt_deg:.0f} degrees from how {base_type} lies at the start:"
          + (f" the team must {turn} at the end." if not then else
             f" the team must {turn} once the {', '.join(_phase_types(asm, build, 1))} parts are attached,"
             f" then {' and '.join(then)}."))
    team = team_placed(kit, asm, build)   # parts two robots place together (ikeabot.preplan.two_hands)
    for t, v in team.items():
        w(f"// {t}: placed by two robots together ({v.text()}).")
    w("import assembly;")
    w("")
    for part in kit.parts:
        for g in groups[part.name]:   # a large kit's blocks (ikeabot.preplan.blocks): a type of their own
            b = blocks.of(part.name, g.name)
            if b is not None:
                w(f"type {block_type(part.name, g.name, names_of_parts)} {{")
                w(f"  {_spots_decl('hole', b.size)}")
                w(f"  property({camel(b.partner)}) partner = None;")
                w("}")
        w(f"type {camel(part.name)} : Part {{")
        for g in groups[part.name]:
            b = blocks.of(part.name, g.name)
            if b is not None:
                w(f"  {_spots_decl(b.name, b.count, block_type(part.name, g.name, names_of_parts))}")
            else:
                w(f"  {_spots_decl(g.name, len(g.holes))}")
        w("  property(bool) carried = False;")
        for t, g in blocks.connectors.get(part.name, ()):
            b = blocks.of(t, g)
            w(f"  property({block_type(t, g, names_of_parts) if b else camel(t)}) {connector_prop(t)} = None;")
        if prop and part.name == base_type:
            w(f"  property(bool) {prop} = True;")
        w("}")
    w("")
    for part in kit.parts:
        init = " installed = True; " if part.name == base_type else ""
        if part.count == 1:
            w(f"object {ident(part.name)}({camel(part.name)}) {{{init}}}")
        elif part.name == base_type:   # the base instance starts installed: its own object
            w(f"object {ident(part.name)}_base({camel(part.name)}) {{{init}}}")
            w(f"group {ident(part.name)}({camel(part.name)}) [{part.count - 1}] {{}}")
        else:
            w(f"group {ident(part.name)}({camel(part.name)}) [{part.count}] {{}}")
    w(f"group delivery_robot(DeliveryRobot) [{delivery_robots}] {{}}")
    w(f"group assembly_robot(AssemblyRobot) [{assembly_robots}] {{}}")
    w("")
    # ---- pick up ---------------------------------------------------------
    for part in kit.parts:
        if part.name == base_type and part.count == 1:
            continue
        v = ident(part.name)
        w(f"action pick_up_{part.name}(robot(DeliveryRobot), {v}({camel(part.name)})) {{")
        w("  pre {")
        w("    robot.arm.holding == None;")
        w(f"    {v}.installed == False;")
        w(f"    {v}.carried == False;")
        w("  }")
        w("  post {")
        w(f"    robot.arm.holding = {v};")
        w(f"    {v}.carried = True;")
        w("  }")
        w("}")
        w("")
    # ---- attach / fasten per kind of mating --------------------------------
    kinds: OrderedDict[tuple, str] = OrderedDict()
    for k, (m, verb) in enumerate(zip(asm.matings, mating_verbs(asm))):
        ga, _ = hole_of(*m.a)
        gb, _ = hole_of(*m.b)
        ta, tb = asm.type_of(m.a[0]), asm.type_of(m.b[0])
        kinds.setdefault((verb, ta, ga.name, tb, gb.name), build.phase_of_mating(k, m))
    names = {}
    for (verb, ta, ga, tb, gb) in kinds:
        base = f"{verb}_{tb}_to_{ta}"
        same = [k for k in kinds if k[0] == verb and k[1] == ta and k[3] == tb]
        names[(verb, ta, ga, tb, gb)] = base if len(same) == 1 else f"{base}_{ga}_{gb}"
    for key, name in names.items():
        verb, ta, ga_name, tb, gb_name = key
        ga = next(g for g in groups[ta] if g.name == ga_name)
        gb = next(g for g in groups[tb] if g.name == gb_name)
        va, vb = (ident(ta), ident(tb)) if ta != tb else (f"{ta}_a", f"{tb}_b")
        end_a, end_b = End(ta, ga_name, va), End(tb, gb_name, vb, fresh=verb == "attach")
        for var in variants(blocks, end_a, end_b, camel, ident):
            _write_link(w, name + var.suffix, key, kinds[key], var, end_a, end_b, ga, gb, team, prop, base_type,
                        base_var, base_count, concrete_names(kit, asm)[base_inst], blocks)
    # ---- team re-orientation ---------------------------------------------
    if prop:
        act = f"flip_{base_type}" if reorient == "flip" else f"stand_{base_type}_upright"
        w(f"action {act}(robot(Robot) [2], {base_var}({camel(base_type)})) {{")
        w("  pre {")
        w("    robot[0].arm.holding == None;")
        w("    robot[1].arm.holding == None;")
        w(f"    {base_var}.{prop} == True;")
        w("  }")
        w("  post {")
        w(f"    {base_var}.{prop} = False;")
        w("    robot[0].tool_coupled = False;")
        w("    robot[1].tool_coupled = False;")
        w("  }")
        w("}")
        w("")
    # ---- goal: every mating made ---------------------------------------------
    concrete = concrete_names(kit, asm)
    member = {}
    for part in kit.parts:
        insts = [i for i, t in kit.instances if t == part.name]
        for n, inst in enumerate(insts):
            member[inst] = ident(part.name) if part.count == 1 else f"{ident(part.name)}[{n}]"
    exact = exact_goal(kit, asm)
    if exact:
        # Listing 2 style: which hole is attached to which (symbolic indices)
        params = [f"{ident(p.name)}({camel(p.name)})" + (f" [{p.count}]" if p.count > 1 else "") for p in kit.parts]
        w(f"goal assembled({', '.join(params)}) {{")
        for m in asm.matings:
            ga, ka = hole_of(*m.a)
            gb, kb = hole_of(*m.b)
            w(f"  {member[m.b[0]]}.{gb.ref(kb)}.attached_to == {member[m.a[0]]}.{ga.ref(ka)};")
    else:
        # large kits: every mated hole is attached (to a hole of a kind it mates with: the actions
        # attach nothing else), the blocks and connectors keeping the structure the assembly's
        # (ikeabot.preplan.blocks); without hole-to-hole conditions the goal's binding is forced,
        # so the planner searches on the symmetry quotient
        w("goal assembled() {")
        mated = {tuple(e) for m in asm.matings for e in (m.a, m.b)}
        seen = set()
        for inst, _ in kit.instances:
            for i in sorted(h for j, h in mated if j == inst):
                g, k = hole_of(inst, i)
                b = blocks.of(asm.type_of(inst), g.name)
                path = b.hole_ref(*b.literal(g.holes[k])) if b else g.ref(k)
                line = f"  {concrete[inst]}.{path}.attached_to != None;"
                if line not in seen:
                    seen.add(line)
                    w(line)
    if prop:
        w(f"  {(member if exact else concrete)[base_inst]}.{prop} == False;")
    w("}")
    return "\n".join(lines) + "\n"


def _write_link(w, name, key, phase, var, end_a, end_b, ga, gb, team, prop, base_type, base_var, base_count,
                base_name, blocks) -> None:
    """One attach or fasten action: `var` (ikeabot.preplan.links) adds its parameters, conditions and effects."""
    verb, ta, _, tb, _ = key
    va, vb = end_a.var, end_b.var
    two = verb == "attach" and tb in team   # a team action, as the flip: robot[0] holds the part
    r = "robot[0]" if two else "robot"
    params = ["robot(Robot) [2]" if two else "robot(AssemblyRobot)", f"{vb}({camel(tb)})", f"{va}({camel(ta)})"]
    params += var.params
    # the base part must be named itself when it has siblings (never re-oriented: `side[0]`)
    named = (ta, tb) + var.args
    need_base = prop and base_type not in named and base_count == 1
    if need_base:
        params.append(f"{base_var}({camel(base_type)})")
    spot_a, spot_b = spot(blocks, end_a, ga.ref(0)), spot(blocks, end_b, gb.ref(0))
    w(f"action {name}({', '.join(params)}) {{")
    w("  pre {")
    if ta == tb:
        w(f"    {va} != {vb};")
    if verb == "attach":
        w(f"    {r}.arm.holding == {vb};")
    else:
        w("    robot.arm.holding == None;")
        w(f"    {vb}.installed == True;")
    if two:
        w("    robot[1].arm.holding == None;")
    else:
        w("    robot.tool_coupled == True;")
    w(f"    {va}.installed == True;")
    w(f"    {spot_a}.attached_to == None;")
    w(f"    {spot_b}.attached_to == None;")
    for c in var.pre:
        w(f"    {c}")
    if prop:   # before the re-orientation: still as built; after it: as it rests
        if need_base:
            who = base_var
        elif base_count > 1:
            who = base_name
        else:
            who = {ta: va, tb: vb, **{t: ident(t) for t in var.args}}[base_type]
        w(f"    {who}.{prop} == {'True' if phase == 1 else 'False'};")
    w("  }")
    w("  post {")
    if verb == "attach":
        w(f"    {r}.arm.holding = None;")
        w(f"    {vb}.installed = True;")
        w(f"    {vb}.carried = False;")
    w(f"    {spot_a}.attached_to = {spot_b};")
    w(f"    {spot_b}.attached_to = {spot_a};")
    for e in var.post:
        w(f"    {e}")
    w("  }")
    w("}")
    w("")


def witness_recipe(kit: Kit, asm, build: Build) -> str:
    """A recipe (``step`` lines) that builds the assembly in the order the
    preplanner found it, the parts the build leaves for after the
    re-orientation after it: evidence that the blueprint's actions reach its
    goal. (The symbolic planner is free to find another order.)"""
    groups = hole_groups(kit, asm)
    base_type = asm.placed[0].type
    member = concrete_names(kit, asm)
    kinds = _mating_kinds(kit, asm, groups)
    team = team_placed(kit, asm, build)
    turn = build.reorientation

    def hole_of(inst, i):
        t = asm.type_of(inst)
        return _hole_ref(groups[t], i, lambda j: kit.part(t).holes[j].through)

    def reorient():
        act = f"flip_{base_type}" if turn == "flip" else f"stand_{base_type}_upright"
        return [f"step {act}([delivery_robot[0], assembly_robot[0]], {member[asm.placed[0].instance]});"]

    blocks = hierarchy(kit, asm, groups)
    replay = Replay(blocks)
    steps = ["step undock_tool(assembly_robot[0]);"]
    phase_of = [build.phase_of_mating(k, m) for k, m in enumerate(asm.matings)]
    verbs = mating_verbs(asm)   # attach or fasten as the blueprint names them: in the search's order
    for phase in (1, 2):
        if phase == 2:
            if not turn:
                break
            steps += reorient()
            if build.steps_after:   # the re-orientation docks the tools
                steps.append("step undock_tool(assembly_robot[0]);")
        for k, m in enumerate(asm.matings):
            if phase_of[k] != phase:
                continue
            ta, tb = asm.type_of(m.a[0]), asm.type_of(m.b[0])
            ga, ka = hole_of(*m.a)
            gb, kb = hole_of(*m.b)
            verb = verbs[k]
            same = [k for k in kinds if k[0] == verb and k[1] == ta and k[3] == tb]
            name = f"{verb}_{tb}_to_{ta}" if len(same) == 1 else f"{verb}_{tb}_to_{ta}_{ga.name}_{gb.name}"
            first, extra = replay.mating((ta, ga.name, m.a[0], ga.holes[ka]), (tb, gb.name, m.b[0], gb.holes[kb]),
                                         verb == "attach")
            kind = variants(blocks, End(ta, ga.name, "a"), End(tb, gb.name, "b", fresh=verb == "attach"), camel, ident)
            if len(kind) > 1:
                name += next(v.suffix for v in kind if (v.suffix == "_first") == first)
            args = [member[m.b[0]], member[m.a[0]]] + ([member[extra]] if extra else [])
            named = (ta, tb) + kind[0].args
            if turn and base_type not in named and kit.part(base_type).count == 1:
                args.append(member[asm.placed[0].instance])
            if verb == "attach":
                steps.append(f"step pick_up_{tb}(delivery_robot[0], {member[m.b[0]]});")
            if verb == "attach" and tb in team:   # placed by the two robots, their tools as they are
                steps.append(f"step {name}([delivery_robot[0], assembly_robot[0]], {', '.join(args)});")
                continue
            if verb == "attach":
                steps.append(f"step hand_off(delivery_robot[0], assembly_robot[0], {member[m.b[0]]});")
            steps.append(f"step {name}(assembly_robot[0], {', '.join(args)});")
    return "\n".join(steps) + "\n"


def concrete_names(kit: Kit, asm) -> dict:
    """ABPL path of each part instance in the blueprint (``leg[2]``,
    ``table_top``; a base part with identical siblings is ``<name>_base``)."""
    base = asm.placed[0]
    out = {}
    for part in kit.parts:
        insts = [i for i, t in kit.instances if t == part.name]
        if part.count == 1:
            out[insts[0]] = ident(part.name)
            continue
        rest = [i for i in insts if not (part.name == base.type and i == base.instance)]
        if part.name == base.type:
            out[base.instance] = f"{ident(part.name)}_base"
        for n, inst in enumerate(rest):
            out[inst] = f"{ident(part.name)}[{n}]"
    return out


def _phase_types(asm, build: Build, phase: int) -> list[str]:
    """The part types attached in `phase` (1: before the re-orientation, 2: after), in order."""
    out = []
    for p in asm.placed[1:]:
        if build.phase.get(p.instance, 1) == phase and p.type not in out:
            out.append(p.type)
    return out


def _fastened_after(asm, build: Build) -> list[str]:
    """'top-trestle' for each pair of part types fastened after the re-orientation though both
    are attached before it."""
    out = []
    for k, (m, verb) in enumerate(zip(asm.matings, mating_verbs(asm))):
        name = f"{asm.type_of(m.a[0])}-{asm.type_of(m.b[0])}"
        if (verb == "fasten" and build.phase_of_mating(k, m) == 2 and build.phase.get(m.a[0], 1) == 1
                and build.phase.get(m.b[0], 1) == 1 and name not in out):
            out.append(name)
    return out


def _mating_kinds(kit, asm, groups):
    def hole_of(inst, i):
        t = asm.type_of(inst)
        return _hole_ref(groups[t], i, lambda j: kit.part(t).holes[j].through)
    kinds = []
    for m, verb in zip(asm.matings, mating_verbs(asm)):
        ga, _ = hole_of(*m.a)
        gb, _ = hole_of(*m.b)
        k = (verb, asm.type_of(m.a[0]), ga.name, asm.type_of(m.b[0]), gb.name)
        if k not in kinds:
            kinds.append(k)
    return kinds
