"""The kind table (dfc.lang.kinds) against the language's definition (the schema's element union)."""

from __future__ import annotations

import typing

import pytest
from pydantic import TypeAdapter

from dfc.lang import schema
from dfc.lang.kinds import KINDS, default_output, initial_value, output_shape, slot_shape


def _schema_kinds() -> dict[str, type]:
    """Each `kind:` value the element union accepts, with its pydantic class."""
    union = typing.get_args(schema.ElementSpec)[0]
    out = {}
    for cls in typing.get_args(union):
        for name in typing.get_args(cls.model_fields["kind"].annotation):
            out[name] = cls
    return out


def test_every_schema_kind_has_one_entry_and_no_entry_lacks_a_schema_class():
    assert set(_schema_kinds()) == set(KINDS)


@pytest.mark.parametrize("name", sorted(KINDS))
def test_an_entry_is_consistent_with_its_class(name):
    kind, cls = KINDS[name], _schema_kinds()[name]
    assert kind.name == name and kind.outputs and set(kind.state) <= set(kind.outputs) and set(kind.probe_only) <= set(kind.outputs)
    assert not kind.slot_rules or len(kind.slot_rules) == len(kind.slots)
    assert kind.dynamic == bool(kind.state), "a kind has state exactly when it is integrated in time"
    assert kind.dynamic == (name in schema.DYNAMIC_KINDS)
    if "initial" in cls.model_fields:  # a file may give the initial state only of a kind that has one
        assert kind.dynamic
    if not kind.in_flow:
        assert kind.dynamic, "only a dynamic kind's outputs can come from the state"


def test_the_schema_tables_are_the_kind_table():
    assert schema.SLOTS == {n: k.slots for n, k in KINDS.items()}
    assert schema.OUTPUTS == {n: k.outputs for n, k in KINDS.items()}


def test_default_outputs_and_the_coupling_steps():
    assert default_output("field") == "sigmoid" and default_output("hebbian") == "to_pre"
    assert default_output("memory_trace") == "activation" and default_output("gain") == "output"
    assert default_output("kernel") == "output"  # a coupling's convolution step
    assert KINDS["hebbian"].coupling_outputs == ("to_pre", "to_post")


def _spec(text: dict):
    return TypeAdapter(schema.ElementSpec).validate_python(text)


def test_initial_values_follow_each_kind_rule():
    assert initial_value("field", _spec({"kind": "field", "tau": "10 ms", "resting_level": -5})) == -5.0
    assert initial_value("field", _spec({"kind": "field", "tau": "10 ms", "resting_level": -5, "initial": 2})) == 2.0
    trace = {"kind": "memory_trace", "tau_build": "1 s", "tau_decay": "2 s"}
    assert initial_value("memory_trace", _spec(trace)) == 0.0
    assert initial_value("memory_trace", _spec({**trace, "initial": 0.25})) == 0.25
    hebbian = _spec({"kind": "hebbian", "pre_shape": [3], "post_shape": [4, 5], "learning_rate": "1 /s"})
    assert initial_value("hebbian", hebbian) == 0.0


def test_slot_and_output_shapes():
    hebbian = _spec({"kind": "hebbian", "pre_shape": [3], "post_shape": [4, 5], "learning_rate": "1 /s"})
    assert [slot_shape("hebbian", hebbian, (), s) for s in ("pre", "post", "gate")] == [(3,), (4, 5), ()]
    assert [output_shape("hebbian", hebbian, (), o) for o in ("to_pre", "to_post", "weights")] == [(3,), (4, 5), (3, 4, 5)]
    trace = _spec({"kind": "memory_trace", "shape": [7], "tau_build": "1 s", "tau_decay": "2 s"})
    assert slot_shape("memory_trace", trace, (7,), "input") == (7,)
    assert slot_shape("memory_trace", trace, (7,), "gate") is None  # 0-D or the trace's shape
    assert slot_shape("boost", None, (7,), "switch") == ()
    assert slot_shape("gain", None, (7,), "input") is None and slot_shape("kernel", None, (7,), "input") is None
