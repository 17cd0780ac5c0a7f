"""The registry of diagnostic codes: one place for every error and warning the compiler reports.

Each code has a short title (used in docs and `abplc explain`) and a severity.
Checks refer to codes by constant; tests assert that every code is documented and
produced by some case (tests/hardening/test_codes.py), and none is registered twice.
Numbers of removed codes (E0204, E0406, W0001, W0003: reserved, never emitted) are
not reused.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class Severity(str, Enum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


@dataclass(frozen=True)
class Code:
    code: str
    title: str
    severity: Severity = Severity.ERROR


_REGISTRY: dict[str, Code] = {}


def _code(code: str, title: str, severity: Severity = Severity.ERROR) -> Code:
    assert code not in _REGISTRY, code
    entry = Code(code, title, severity)
    _REGISTRY[code] = entry
    return entry


def all_codes() -> tuple[Code, ...]:
    return tuple(sorted(_REGISTRY.values(), key=lambda c: c.code))


def lookup(code: str) -> Code | None:
    return _REGISTRY.get(code)


# --- E00xx: lexical and syntax ------------------------------------------------
SYNTAX_UNEXPECTED_TOKEN = _code("E0001", "unexpected token")
SYNTAX_UNEXPECTED_CHAR = _code("E0002", "unexpected character")
SYNTAX_UNEXPECTED_EOF = _code("E0003", "unexpected end of file")
SYNTAX_MISSING_SEMICOLON = _code("E0004", "missing `;`")
SYNTAX_UNTERMINATED_COMMENT = _code("E0005", "unterminated block comment")
SYNTAX_BAD_INTEGER = _code("E0006", "invalid integer")
SYNTAX_UNTERMINATED_STRING = _code("E0007", "unterminated string")
SYNTAX_TOO_DEEP = _code("E0008", "blocks nested too deeply")

# --- E01xx: names and declarations --------------------------------------------
UNKNOWN_TYPE = _code("E0101", "unknown type")
UNKNOWN_NAME = _code("E0102", "unknown name")
UNKNOWN_MEMBER = _code("E0103", "unknown member")
DUPLICATE_DECLARATION = _code("E0104", "duplicate declaration")
DUPLICATE_PARAMETER = _code("E0105", "duplicate parameter")
UNKNOWN_ACTION = _code("E0106", "unknown action")
INHERITANCE_CYCLE = _code("E0107", "inheritance cycle")
BAD_BASE_TYPE = _code("E0108", "invalid base type")
MEMBER_SHADOWS_INHERITED = _code("E0109", "member redeclares an inherited member")
RESERVED_NAME = _code("E0110", "reserved name")
DUPLICATE_STEP_LABEL = _code("E0111", "duplicate step label")
UNKNOWN_STEP_LABEL = _code("E0112", "unknown step label")
TYPE_CONTAINS_ITSELF = _code("E0113", "type contains itself")

# --- E02xx: types ---------------------------------------------------------------
TYPE_MISMATCH = _code("E0201", "mismatched types")
MISSING_BOOL_DEFAULT = _code("E0202", "bool property without a default")
BAD_PROPERTY_TYPE = _code("E0203", "invalid property type")
ASSIGN_TO_FIXED = _code("E0205", "assignment to a fixed sub-object")
TRAVERSE_PROPERTY = _code("E0206", "path goes through a property")
REF_TYPE_MISMATCH = _code("E0207", "object of the wrong type")
COMPARE_INCOMPATIBLE = _code("E0208", "comparison can never be true")
ASSIGN_TO_PARAMETER = _code("E0209", "assignment to a parameter or object")
NOT_AN_OBJECT = _code("E0210", "not an object")

# --- E03xx: groups ----------------------------------------------------------------
INDEX_OUT_OF_BOUNDS = _code("E0301", "group index out of bounds")
INDEX_NOT_GROUP = _code("E0302", "index on something that is not a group")
GROUP_NEEDS_INDEX = _code("E0303", "group used without an index")
ZERO_SIZE_GROUP = _code("E0304", "group of size zero")
GROUP_PARAM_TOO_BIG = _code("E0305", "group parameter larger than the objects available")
PROGRAM_TOO_LARGE = _code("E0306", "program too large")

# --- E04xx: actions, goals, initial state -----------------------------------------
CONFLICTING_ASSIGNMENT = _code("E0401", "conflicting assignments in one `post`")
DUPLICATE_BLOCK = _code("E0402", "`pre` or `post` given twice")
CONFLICTING_INITIAL = _code("E0403", "conflicting initial-state assignments")
CONTRADICTORY_PRE = _code("E0404", "contradictory preconditions")
NO_GOAL = _code("E0405", "no goal declared")

# --- E05xx: recipes -----------------------------------------------------------------
STEP_ARITY = _code("E0501", "wrong number of arguments")
STEP_ARG_TYPE = _code("E0502", "argument of the wrong type")
STEP_ARG_GROUP = _code("E0503", "group argument mismatch")
STEP_BAD_BINDING = _code("E0504", "invalid binding in `with`")
STEP_DISTINCT = _code("E0505", "members of a group parameter must be distinct")

# --- E06xx: imports and files ---------------------------------------------------------
IMPORT_NOT_FOUND = _code("E0601", "imported file not found")
IMPORT_CYCLE = _code("E0602", "import cycle")
FILE_UNREADABLE = _code("E0603", "file cannot be read")
FILE_TOO_LARGE = _code("E0604", "file too large")

# --- E07xx: planning and execution ------------------------------------------------------
RECIPE_STEP_FAILS = _code("E0701", "recipe step not executable")
RECIPE_GOAL_UNMET = _code("E0702", "recipe does not reach the goal")
UNSOLVABLE = _code("E0703", "the task has no solution")
PLAN_FILE_BAD = _code("E0704", "external plan cannot be read")

# --- W: warnings ----------------------------------------------------------------------
SYMMETRY_BROKEN = _code("W0002", "literal index breaks a group's symmetry", Severity.WARNING)
