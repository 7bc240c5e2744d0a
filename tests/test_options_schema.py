"""The service's Options model is pinned to the method registry.

The HTTP schema is written out by hand (readable models, a stable OpenAPI document), so this
test is what keeps it from drifting: every option a registered method declares is a field,
with the same choices and lower limits, and none is required.
"""

from __future__ import annotations

import enum
import typing

from service.schemas.options import HIDDEN_OPTIONS, Options
from solvers import METHODS, method_options


def _declared() -> dict[str, typing.Any]:
    specs: dict[str, typing.Any] = {}
    for method in METHODS:
        for name, spec in method_options(method).items():
            if name not in HIDDEN_OPTIONS:
                specs.setdefault(name, []).append(spec)
    return specs


def _choice_values(annotation: typing.Any) -> set[typing.Any] | None:
    """The values of the enum (or literal) in ``annotation`` (``X | None``), else None."""
    for arg in typing.get_args(annotation):
        if typing.get_origin(arg) is typing.Annotated:
            arg = typing.get_args(arg)[0]
        if typing.get_origin(arg) is typing.Literal:
            return set(typing.get_args(arg))
        if isinstance(arg, type) and issubclass(arg, enum.Enum):
            return {member.value for member in arg}
    return None


def test_every_registered_option_is_a_field_with_its_choices() -> None:
    fields = Options.model_fields
    schema = Options.model_json_schema()["properties"]
    for name, specs in _declared().items():
        assert name in fields, f"option {name!r} of the registry is missing from Options"
        assert not fields[name].is_required()
        choices = {c for spec in specs if spec.choices for c in spec.choices}
        given = _choice_values(fields[name].annotation)
        if choices:
            assert given == choices, f"{name}: schema {given} vs registry {choices}"
        minimum = max((s.minimum for s in specs if s.minimum is not None), default=None)
        if minimum is not None:
            bounds = [b.get("minimum", b.get("exclusiveMinimum")) for b in schema[name]["anyOf"]]
            assert minimum in bounds, f"{name}: registry minimum {minimum}, schema {bounds}"
        maximum = min((s.maximum for s in specs if s.maximum is not None), default=None)
        if maximum is not None:  # the schema may cap lower (the service's own limits)
            tops = [b.get("maximum", b.get("exclusiveMaximum")) for b in schema[name]["anyOf"]]
            top = min((t for t in tops if t is not None), default=None)
            assert top is not None and top <= maximum, f"{name}: registry {maximum}, schema {tops}"


def test_options_has_no_field_the_registry_does_not_declare() -> None:
    assert set(Options.model_fields) <= set(_declared())
