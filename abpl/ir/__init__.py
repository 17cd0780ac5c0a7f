"""The typed intermediate representation (see model.py) and its evaluation helpers."""

from .model import (
    BOOL, OBJECT, Action, Condition, Const, Effect, Goal, Member, ObjectInfo, ObjTerm, Param,
    Program, PropertyInfo, PropTerm, Root, Schema, StateVar, Step, SubObjectInfo, Symbol, Term,
    TypeInfo, ValueType,
)

__all__ = [
    "BOOL", "OBJECT", "Action", "Condition", "Const", "Effect", "Goal", "Member", "ObjectInfo",
    "ObjTerm", "Param", "Program", "PropertyInfo", "PropTerm", "Root", "Schema", "StateVar",
    "Step", "SubObjectInfo", "Symbol", "Term", "TypeInfo", "ValueType",
]
