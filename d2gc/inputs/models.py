"""Typed pydantic v2 models of a design, generated from the parameter table.

``DesignModel`` mirrors the plain format (``{"meta": {...}, "sleeve": {"cuff": {...}}}``):
one nested model per group, one typed field per parameter with its range and default.
They give typed attribute access (``model.sleeve.cuff.type``) to code that wants it; the
readers in :mod:`d2gc.inputs.design` remain the validators that produce diagnostics.
Group keys with dashes (``flare-skirt``) become fields with underscores and the original
key as alias.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Annotated, Any, Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, create_model

from d2gc.inputs.params import PARAMS, Kind, Param

_CONFIG = ConfigDict(extra="forbid", populate_by_name=True, frozen=True)


def _field_type(p: Param) -> Any:
    if p.kind is Kind.BOOL:
        return bool
    if p.kind is Kind.INT:
        return Annotated[int, Field(ge=p.low, le=p.high)]
    if p.kind is Kind.FLOAT:
        return Annotated[float, Field(ge=p.low, le=p.high)]
    options = tuple(o for o in p.options if o is not None)
    literal = Literal[options]  # type: ignore[valid-type]
    return Optional[literal] if p.kind is Kind.SELECT_NULL else literal


def _class_name(path: str) -> str:
    return "".join(part.capitalize() for part in path.replace("-", "_").replace(".", "_").split("_")) + "Params"


def _build(tree: dict, path: str) -> type[BaseModel]:
    fields: dict[str, Any] = {}
    for key, child in tree.items():
        name = key.replace("-", "_")
        child_path = f"{path}.{key}" if path else key
        if isinstance(child, Param):
            fields[name] = (_field_type(child), Field(default=child.default, alias=key,
                                                      description=child.description))
        else:
            model = _build(child, child_path)
            fields[name] = (model, Field(default_factory=model, alias=key))
    return create_model(_class_name(path or "design"), __config__=_CONFIG, **fields)


@lru_cache(maxsize=1)
def design_model() -> type[BaseModel]:
    """The model class of a whole design (built once)."""
    tree: dict = {}
    for p in PARAMS:
        *groups, leaf = p.path.split(".")
        node = tree
        for g in groups:
            node = node.setdefault(g, {})
        node[leaf] = p
    return _build(tree, "")


def to_model(plain_design: dict) -> BaseModel:
    """Typed model of a plain design mapping (the value under ``design:``)."""
    return design_model().model_validate(plain_design)
