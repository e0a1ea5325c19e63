"""Wrong bindings are errors before the run starts, naming the bindings file and line, what is wrong and the fix.

The first three go through ``dfc run --world panda --bindings BAD.yaml`` as a user would: exit code 1, the
diagnostics, no recording, no step. The others call ``attach_world`` (what ``dfc run`` calls) on the compiled
curiosity architecture and the real Panda world, which is not even reset (no physics server) when they fail.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import dfc
from adapters_helpers import CURIOSITY, PANDA_BINDINGS, ROOT, dfc as run_dfc
from dfc.adapters.binding import attach_world, check_bindings, load_bindings, make_world
from dfc.adapters.world import ChannelSpec
from dfc.graph.network import build_network
from dfc.lang.diagnostics import DiagnosticError, Diagnostics
from dfc.lang.loader import load
from dfc.runtime.simulator import Simulator

GOOD = PANDA_BINDINGS.read_text()


def edited(replacements: dict[str, str]) -> str:
    text = GOOD
    for old, new in replacements.items():
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def where(text: str, line_text: str, at: str) -> str:
    """``LINE:COL`` of ``at`` in the (only) line of ``text`` that starts with ``line_text`` after its indent."""
    (number,) = [i for i, line in enumerate(text.splitlines(), 1) if line.strip().startswith(line_text)]
    line = text.splitlines()[number - 1]
    return f"{number}:{line.index(at, line.index(line_text)) + 1}"


CLI_CASES = {
    "unknown port names": (
        {"  error_time: error_time": "  error_time: eror_time", "  dmp_neurons: selected_dmp": "  dmp_neurons: selected_dmps"},
        [
            ("error_time: eror_time", "eror_time", "the architecture has no input port `eror_time`", "did you mean `error_time`?"),
            ("dmp_neurons: selected_dmps", "selected_dmps", "the architecture has no output port `selected_dmps`", "did you mean `selected_dmp`?"),
        ],
    ),
    "unknown sensor and actuator names": (
        {"  visible_objects: visible_objects": "  visible_object: visible_objects", "  dmp_neurons: selected_dmp": "  dmp_neuron: selected_dmp"},
        [
            ("visible_object:", "visible_object", "the panda world has no sensor `visible_object`", "did you mean `visible_objects`?"),
            ("dmp_neuron:", "dmp_neuron", "the panda world has no actuator `dmp_neuron`", "did you mean `dmp_neurons`?"),
        ],
    ),
    "shape mismatch between a sensor and its port": (
        {"  visible_objects: visible_objects": "  visible_objects: dmp_created", "  dmp_created: dmp_created": "  dmp_created: visible_objects"},
        [
            ("visible_objects: dmp_created", "dmp_created", "sensor `visible_objects` gives shape [100] but port `dmp_created` has shape [20]",
             "bind `visible_objects` to an input port of shape [100], or give `dmp_created` that shape in the architecture"),
            ("dmp_created: visible_objects", "visible_objects", "sensor `dmp_created` gives shape [20] but port `visible_objects` has shape [100]",
             "bind `dmp_created` to an input port of shape [20]"),
        ],
    ),
}


@pytest.mark.parametrize("case", list(CLI_CASES))
def test_dfc_run_reports_wrong_bindings_before_any_step(case, tmp_path):
    replacements, expected = CLI_CASES[case]
    bad = tmp_path / "bad.yaml"
    bad.write_text(edited(replacements))
    record = tmp_path / "run.h5"
    result = run_dfc("run", CURIOSITY.relative_to(ROOT), "--world", "panda", "--bindings", bad, "--duration", "1s", "--record", record)
    assert result.returncode == 1, result.stderr
    text = bad.read_text()
    diagnostics = re.findall(r"^(\S+?):(\d+:\d+): error: (.*)\n    hint: (.*)$", result.stderr, re.MULTILINE)
    assert len(diagnostics) == len(expected), result.stderr
    for (line_text, at, message, hint), (file, position, got_message, got_hint) in zip(expected, diagnostics):
        assert (file, position, got_message) == (str(bad), where(text, line_text, at), message)
        assert hint in got_hint
    assert not record.exists(), "no recording for a run that never started"
    assert "steps (" not in result.stderr and "Traceback" not in result.stderr and "internal error" not in result.stderr


# ------------------------------------------------------------------------------------------------ in-process
@pytest.fixture(scope="module")
def curiosity():
    diag = Diagnostics()
    architecture = load(CURIOSITY, [], [], diag)
    stepper = dfc.compile(build_network(architecture, diag))
    return architecture, Simulator(stepper)


def diagnostics_of(curiosity, tmp_path: Path, text: str, world: str = "panda") -> list[str]:
    architecture, sim = curiosity
    path = tmp_path / "bindings.yaml"
    path.write_text(text)
    with pytest.raises(DiagnosticError) as caught:
        attach_world(sim, world, {}, path, architecture)
    return [d.format() for d in caught.value.diagnostics.sorted()]


def test_an_output_port_bound_as_a_sensor_and_an_input_port_as_an_actuator(curiosity, tmp_path):
    text = edited({"  visible_objects: visible_objects": "  visible_objects: object_decision", "  explore: explore": "  explore: ee_moving"})
    sensor, actuator = diagnostics_of(curiosity, tmp_path, text)
    assert sensor.startswith(f"{tmp_path / 'bindings.yaml'}:{where(text, 'visible_objects: object_decision', 'object_decision')}: error: `object_decision` is an output port of the architecture; a sensor feeds an input port")
    assert "bind it under `actuators:`" in sensor
    assert f":{where(text, 'explore: ee_moving', 'ee_moving')}: error: `ee_moving` is an input port of the architecture; an actuator is driven by an output port" in actuator
    assert "bind it under `sensors:`" in actuator


def test_elements_inside_modules_are_not_ports_of_the_architecture(curiosity, tmp_path):
    text = edited({"  error: error\n": "  error: locus_coeruleus.errors\n", "  exploit: exploit": "  exploit: locus_coeruleus.exploit_node"})
    sensor, actuator = diagnostics_of(curiosity, tmp_path, text)
    assert "error: `locus_coeruleus.errors` is an input port inside module `locus_coeruleus`, not a top-level input port" in sensor
    assert "error: `locus_coeruleus.exploit_node` is a field inside module `locus_coeruleus`, not a top-level output port" in actuator
    assert "add a top-level `exploit_node: {kind: output_port}` coupled from `locus_coeruleus.exploit_node`" in actuator


def test_two_sensors_cannot_feed_one_input_port(curiosity, tmp_path):
    text = edited({"  error_time: error_time": "  error_time: ee_moving"})
    (message,) = diagnostics_of(curiosity, tmp_path, text)
    first = where(text, "ee_moving: ee_moving", "ee_moving").split(":")[0]
    assert f"error: input port `ee_moving` is already fed by sensor `ee_moving` (line {first}); an input port takes one sensor" in message


def test_a_binding_must_name_a_port(curiosity, tmp_path):
    text = edited({"  error: error\n": "  error:\n", "  ee_moving: ee_moving": "  ee_moving: [ee_moving, error]"})
    listed, empty = diagnostics_of(curiosity, tmp_path, text)
    line = where(text, "error:", "error").split(":")[0]
    assert f":{line}:9: error: `sensors: error` must name an input port of the architecture, got nothing" in empty
    assert f":{where(text, 'ee_moving:', '[')}: error: `sensors: ee_moving` must name an input port of the architecture, got `['ee_moving', 'error']`" in listed


def test_bindings_of_another_world(curiosity, tmp_path):
    replay = (ROOT / "architectures/curiosity/bindings/replay.yaml").read_text()
    (message,) = diagnostics_of(curiosity, tmp_path, replay, world="panda")
    assert ":1:8: error: this bindings file binds world `replay`, but the run asks for world `panda`" in message
    assert "run with --world replay" in message


def test_channel_dtypes_must_suit_the_architecture(tmp_path):
    """Sensors may give bool/int/float (cast to the architecture's floats); actuators get floats."""
    diag = Diagnostics()
    architecture = load(ROOT / "examples/worlds/pointer.yaml", [], [], diag)
    stepper = dfc.compile(build_network(architecture, diag))
    bindings = load_bindings(ROOT / "examples/worlds/bindings/pointer.yaml")
    world = make_world(f"{ROOT}/examples/worlds/pointer.py:make_world", {})  # the example of docs/adapters.md
    check_bindings(bindings, world, stepper)  # float64 both ways: fine
    world.sensors = {"light": ChannelSpec((100,), dtype="bool")}
    check_bindings(bindings, world, stepper)  # booleans become 0.0 / 1.0
    world.sensors = {"light": ChannelSpec((100,), dtype="complex128")}
    world.actuators = {"pointer": ChannelSpec((100,), dtype="int64")}
    with pytest.raises(DiagnosticError) as caught:
        check_bindings(bindings, world, stepper)
    sensor, actuator = [d.format() for d in caught.value.diagnostics.sorted()]
    assert "pointer.yaml:6:10: error: sensor `light` gives complex128 values; an input port takes real numbers (bool, int or float), cast to float64" in sensor
    assert "pointer.yaml:8:12: error: actuator `pointer` takes int64 values but output ports give float64 floats" in actuator
    assert "convert (e.g. threshold) its values inside the world" in actuator
    assert np.dtype(stepper.dtype) == np.float64


def test_command_line_world_options_override_the_bindings_options(curiosity):
    """What ``--object cube,ball --world-option motion={...} --world-option spawn_jitter=0.01`` give the world."""
    architecture, sim = curiosity
    options = {"objects": ["cube", "ball"], "motion": "{push_speed: 0.2, move_speed: 0.4}", "spawn_jitter": "0.01"}
    attached = attach_world(sim, "panda", options, PANDA_BINDINGS, architecture)  # bindings say objects: [cube]
    try:
        config = attached.world.config
        assert [spec.name for spec in config.objects] == ["cube", "ball"]
        assert (config.motion.push_speed, config.motion.move_speed, config.spawn_jitter) == (0.2, 0.4, 0.01)
        assert set(attached.world.object_poses()) == {"cube", "ball"}  # reset: the scene is built
    finally:
        attached.close()


def test_a_bad_world_option_names_the_option_and_where_options_come_from(curiosity):
    architecture, sim = curiosity
    with pytest.raises(ValueError) as caught:
        attach_world(sim, "panda", {"push_speed": "0.2"}, PANDA_BINDINGS, architecture)
    message = str(caught.value)
    assert message.startswith("bad option for world `panda`: unknown world option(s) ['push_speed']; known: [")
    assert f"(options come from `options:` in {PANDA_BINDINGS} and from --object/--world-option)" in message
