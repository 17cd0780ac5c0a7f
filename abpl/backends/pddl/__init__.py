"""PDDL backend: `emit_pddl(program, profile)` → (domain, problem) texts; plans in and out.

- syntax.py: the PDDL model (formulas, actions, domain, problem as frozen data) and the
  requirements derived from it; printer.py: its deterministic text.
- naming.py: object, type, predicate and action names, case variants, parameter layouts.
- facts.py: what the parameter analyses (abpl/analysis/) allow for one schema;
  builder.py: one schema's variables, preconditions and effects; emit.py: the domain
  and problem; plans.py: plans written and read back.
"""

from .emit import PROFILES, emit_model, emit_pddl, layouts
from .naming import PddlUnsupported
from .plans import PlanFileError, equivalent_plans, read_pddl_plan, write_pddl_plan

__all__ = ["PROFILES", "PddlUnsupported", "PlanFileError", "emit_model", "emit_pddl", "equivalent_plans", "layouts", "read_pddl_plan",
           "write_pddl_plan"]
