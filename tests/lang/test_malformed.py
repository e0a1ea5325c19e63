"""Malformed architectures: each is rejected by ``dfc validate`` with exit code 1, no traceback, and an
error that names the right file and line and says something specific about the mistake.

Each case is a small tree of files. The line(s) where the error must be reported carry a trailing
``# <- error`` comment (when several lines carry it, the error may point at any of them; they are the
same mistake, e.g. a mapping and its first key). A case without any marker expects an error without a
line, at the location ``where`` (the command line, or a whole file).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
import pytest

from lang_helpers import FileContent, assert_clean_exit, invoke, parse_diagnostics, same_file, write_tree

MARK = "# <- error"
H = "name: t\ndt: 20 ms\n"


def _save(array: np.ndarray):
    return lambda path: np.save(path, array)


@dataclass(frozen=True)
class Case:
    id: str
    files: dict[str, FileContent]
    phrases: tuple[str, ...]  # each must occur in the error's message
    hint: str = ""  # must occur in the error's hint
    args: tuple[str, ...] = ()
    where: Optional[str] = None  # for an error without a line: its exact location text

    def marked(self) -> tuple[Optional[str], set[int]]:
        """The file holding the ``# <- error`` markers and the marked line numbers."""
        hits = {
            name: {i for i, line in enumerate(content.splitlines(), start=1) if MARK in line}
            for name, content in ((n, textwrap.dedent(c)) for n, c in self.files.items() if isinstance(c, str))
        }
        hits = {name: lines for name, lines in hits.items() if lines}
        assert len(hits) <= 1, f"{self.id}: markers in more than one file"
        return next(iter(hits.items()), (None, set()))


def case(name: str, main: str, *phrases: str, hint: str = "", args: tuple[str, ...] = (), where: Optional[str] = None, **files: FileContent) -> Case:
    tree: dict[str, FileContent] = {"main.yaml": main}
    tree.update({name.replace("__", "/").replace("_yaml", ".yaml").replace("_npy", ".npy"): c for name, c in files.items()})
    return Case(name, tree, phrases, hint, args, where)


MODULE_WITH_PORTS = """\
parameters:
  resting: -4
elements:
  inp: {kind: input_port, shape: [10]}
  x: {kind: field, shape: [10], tau: 100 ms, resting_level: "${resting}"}
  out: {kind: output_port, shape: [10]}
couplings:
  - {from: inp, to: x}
  - {from: x, to: out}
"""

CASES: list[Case] = [
    # ---- keys, kinds, types, values -------------------------------------------------------------
    case("typo_key_suggests_resting_level", H + """\
elements:
  u:
    kind: field
    tau: 100 ms
    resting_leve: -5  # <- error
""", "unknown key `resting_leve`", hint="did you mean `resting_level`"),
    case("unknown_kind_suggests_field", H + """\
elements:
  u:
    kind: feild  # <- error
    tau: 100 ms
    resting_level: -5
""", "unknown kind `feild`", hint="did you mean `field`"),
    case("missing_kind", H + """\
elements:
  u: {tau: 100 ms, resting_level: -5}  # <- error
""", "needs a `kind`", hint="field"),
    case("top_level_key_typo_suggests_elements", H + """\
element:  # <- error
  u: {kind: field, tau: 100 ms, resting_level: -5}
""", "unknown key `element`", hint="did you mean `elements`"),
    case("coupling_key_typo_suggests_gain", H + """\
elements:
  b: {kind: boost, amplitude: 1}
  u: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - {from: b, to: u, gian: 2}  # <- error
""", "unknown key `gian`", hint="did you mean `gain`"),
    case("module_instance_key_typo_suggests_parameters", H + """\
modules:
  m:
    file: mod.yaml
    paramters: {resting: -3}  # <- error
""", "unknown key `paramters`", hint="did you mean `parameters`", mod_yaml=MODULE_WITH_PORTS),
    case("wrong_type_text_for_a_number", H + """\
elements:
  u:
    kind: field
    tau: 100 ms
    resting_level: minus five  # <- error
""", "`resting_level`", "valid number"),
    case("negative_tau", H + """\
elements:
  u:
    kind: field
    tau: -100 ms  # <- error
    resting_level: -5
""", "`tau`", "greater than 0"),
    case("zero_sigma_of_gauss_input", H + """\
elements:
  s:
    kind: gauss_input
    shape: [10]
    center: 5
    sigma: 0  # <- error
""", "`sigma`", "greater than 0"),
    case("zero_sigma_of_named_kernel", H + """\
kernels:
  k:
    kind: gauss
    sigma: 0  # <- error
""", "kernel `k`", "`sigma`", "greater than 0"),
    case("zero_cells_in_shape", H + """\
elements:
  u:
    kind: field
    shape: [0]  # <- error
    tau: 100 ms
    resting_level: -5
""", "shape", "greater than or equal to 1"),
    case("missing_required_tau", H + """\
elements:
  u:  # <- error
    kind: field  # <- error
    resting_level: -5
""", "missing required key `tau`", hint="tau"),
    case("unknown_border_value_suggests_cyclic", H + """\
elements:
  u:
    kind: field
    shape: [10]
    tau: 100 ms
    resting_level: -5
    border: cyclc  # <- error
""", "`border` cannot be 'cyclc'", hint="did you mean `cyclic`"),
    case("unknown_dtype", """\
name: t
dt: 20 ms
dtype: float16  # <- error
""", "`dtype` cannot be 'float16'"),
    case("negative_seed", """\
name: t
dt: 20 ms
seed: -1  # <- error
""", "`seed`", "greater than or equal to 0"),
    # ---- units ---------------------------------------------------------------------------------
    case("bad_unit_mz", """\
name: t
dt: 20 mz  # <- error
""", "unknown time unit 'mz'"),
    case("missing_unit_dt", """\
name: t
dt: 0.02  # <- error
""", "`dt`", "has no unit"),
    case("missing_unit_tau", H + """\
elements:
  u:
    kind: field
    tau: 100  # <- error
    resting_level: -5
""", "`tau`", "has no unit"),
    case("rate_without_per_unit", H + """\
elements:
  ramp:
    kind: iterative_boost
    rate: 0.35  # <- error
    limit: 3
""", "`rate`", "expected a rate"),
    case("missing_top_level_dt", """\
name: t  # <- error
elements:
  u: {kind: field, tau: 100 ms, resting_level: -5}
""", "needs `dt`", hint="dt: 20 ms"),
    # ---- references ----------------------------------------------------------------------------
    case("unknown_element_suggests_stimulus", H + """\
elements:
  stimulus: {kind: boost, amplitude: 1}
  u: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - from: stimulis  # <- error
    to: u
""", "unknown element `stimulis`", hint="did you mean `stimulus`"),
    case("unknown_kernel_name_suggests_excite", H + """\
kernels:
  excite: {kind: gauss, sigma: 3}
elements:
  u:
    kind: field
    shape: [10]
    tau: 100 ms
    resting_level: -5
    lateral: excit  # <- error
""", "unknown kernel `excit`", hint="did you mean `excite`"),
    case("unknown_kernel_kind_in_kernels_suggests_gauss", H + """\
kernels:
  k:
    kind: gaus  # <- error
    sigma: 3
""", "unknown kind `gaus`", hint="did you mean `gauss`"),
    case("unknown_kernel_kind_inline_suggests_gauss", H + """\
elements:
  u:
    kind: field
    shape: [10]
    tau: 100 ms
    resting_level: -5
    lateral: {kind: gaus, sigma: 3}  # <- error
""", "`gaus`", hint="did you mean `gauss`"),
    case("unknown_slot_suggests_gate", H + """\
elements:
  b: {kind: boost, amplitude: 1}
  m: {kind: memory_trace, tau_build: 1 s, tau_decay: 2 s}
couplings:
  - {from: b, to: m, slot: gat}  # <- error
""", "no input slot `gat`", hint="did you mean `gate`"),
    case("unknown_output_suggests_activation", H + """\
elements:
  u: {kind: field, tau: 100 ms, resting_level: -5}
  v: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - {from: u, to: v, output: activaton}  # <- error
""", "no output `activaton`", hint="did you mean `activation`"),
    case("coupling_into_a_source", H + """\
elements:
  b: {kind: boost, amplitude: 1}
  g: {kind: gauss_input, shape: [10], center: 5, sigma: 2}
couplings:
  - {from: b, to: g}  # <- error
""", "`g` (gauss_input) takes no inputs"),
    case("duplicate_element_name", H + """\
elements:
  u: {kind: field, tau: 100 ms, resting_level: -5}
  u: {kind: field, tau: 100 ms, resting_level: -3}  # <- error
""", "duplicate key `u`", hint="already defined at line 4"),
    case("duplicate_key_in_a_coupling", H + """\
elements:
  a: {kind: boost, amplitude: 1}
  b: {kind: boost, amplitude: 2}
  u: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - {from: a, to: u, from: b}  # <- error
""", "duplicate key `from`"),
    case("element_name_with_a_dot", H + """\
elements:
  my.field: {kind: field, tau: 100 ms, resting_level: -5}  # <- error
""", "`my.field` is not a valid name"),
    case("element_name_with_a_space", H + """\
elements:
  my field: {kind: field, tau: 100 ms, resting_level: -5}  # <- error
""", "`my field` is not a valid name"),
    # ---- shapes and projections ------------------------------------------------------------------
    case("shape_mismatch_1d_into_2d", H + """\
elements:
  s: {kind: gauss_input, shape: [10], center: 5, sigma: 2}
  u: {kind: field, shape: [10, 10], tau: 100 ms, resting_level: -5}
couplings:
  - {from: s, to: u}  # <- error
""", "shape mismatch", "shape [10]", "shape [10, 10]", hint="projection"),
    case("shape_mismatch_2d_into_0d", H + """\
elements:
  s: {kind: gauss_input, shape: [10, 10], center: [5, 5], sigma: 2}
  u: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - {from: s, to: u}  # <- error
""", "shape mismatch", "shape [10, 10]", "0-D", hint="drop"),
    case("boost_switch_from_a_2d_source", H + """\
elements:
  s: {kind: gauss_input, shape: [10, 10], center: [5, 5], sigma: 2}
  b: {kind: boost, amplitude: 1}
couplings:
  - {from: s, to: b, slot: switch}  # <- error
""", "[switch]", "0-D"),
    case("gate_of_a_wrong_shape", H + """\
elements:
  s: {kind: gauss_input, shape: [10], center: 5, sigma: 2}
  g: {kind: gauss_input, shape: [20], center: 5, sigma: 2}
  m: {kind: memory_trace, shape: [10], tau_build: 1 s, tau_decay: 2 s}
couplings:
  - {from: s, to: m}
  - {from: g, to: m, slot: gate}  # <- error
""", "the gate of `m`", "shape [20]"),
    case("sum_of_inputs_of_different_shapes", H + """\
elements:
  a: {kind: gauss_input, shape: [10], center: 5, sigma: 2}
  b: {kind: gauss_input, shape: [20], center: 5, sigma: 2}
  total: {kind: sum}
  u: {kind: field, shape: [10], tau: 100 ms, resting_level: -5}
couplings:
  - {from: a, to: total}
  - {from: b, to: total}  # <- error
  - {from: total, to: u}
""", "combines inputs of shape [10] and shape [20]"),
    case("declared_shape_of_a_gain_differs_from_its_input", H + """\
elements:
  s: {kind: gauss_input, shape: [10], center: 5, sigma: 2}
  g: {kind: gain, factor: 2, shape: [5]}  # <- error
  u: {kind: field, shape: [5], tau: 100 ms, resting_level: -5}
couplings:
  - {from: s, to: g}
  - {from: g, to: u}
""", "declared with shape [5]", "shape [10]"),
    case("projection_mapping_of_wrong_length", H + """\
elements:
  s: {kind: gauss_input, shape: [10, 10], center: [5, 5], sigma: 2}
  u: {kind: field, shape: [10], tau: 100 ms, resting_level: -5}
couplings:
  - {from: s, to: u, projection: {mapping: [0]}}  # <- error
""", "mapping has 1 entries", "2 dimension(s)"),
    case("projection_of_two_dimensions_onto_one", H + """\
elements:
  s: {kind: gauss_input, shape: [10, 10], center: [5, 5], sigma: 2}
  u: {kind: field, shape: [10], tau: 100 ms, resting_level: -5}
couplings:
  - {from: s, to: u, projection: {mapping: [0, 0]}}  # <- error
""", "two input dimensions map to the same output dimension"),
    case("projection_expansion_without_shape", H + """\
elements:
  s: {kind: gauss_input, shape: [10], center: 5, sigma: 2}
  p: {kind: projection, mapping: [1]}  # <- error
  u: {kind: field, shape: [10, 10], tau: 100 ms, resting_level: -5}
couplings:
  - {from: s, to: p}
  - {from: p, to: u}
""", "creates new dimensions", "`shape`"),
    case("projection_to_an_output_dimension_that_does_not_exist", H + """\
elements:
  s: {kind: gauss_input, shape: [10], center: 5, sigma: 2}
  u: {kind: field, shape: [10], tau: 100 ms, resting_level: -5}
couplings:
  - {from: s, to: u, projection: {mapping: [1]}}  # <- error
""", "output dimension 1", "1 dimension(s)"),
    case("resize_that_changes_the_number_of_dimensions", H + """\
elements:
  s: {kind: gauss_input, shape: [10, 10], center: [5, 5], sigma: 2}
  r: {kind: resize, shape: [20]}  # <- error
  u: {kind: field, shape: [20], tau: 100 ms, resting_level: -5}
couplings:
  - {from: s, to: r}  # <- error
  - {from: r, to: u}
""", "dimension"),
    case("gauss_input_sigma_list_longer_than_its_dimensions", H + """\
elements:
  s:
    kind: gauss_input
    shape: [10, 10]
    center: [5, 5]
    sigma: [1, 2, 3]  # <- error
""", "sigma"),
    case("gauss_input_center_list_shorter_than_its_dimensions", H + """\
elements:
  s:
    kind: gauss_input
    shape: [4, 5, 6]
    center: [1, 2]  # <- error
    sigma: 2
""", "center"),
    case("resize_of_inputs_with_different_shapes", H + """\
elements:
  a: {kind: gauss_input, shape: [10], center: 5, sigma: 2}
  b: {kind: gauss_input, shape: [7], center: 3, sigma: 2}
  r: {kind: resize, shape: [20]}
  u: {kind: field, shape: [20], tau: 100 ms, resting_level: -5}
couplings:
  - {from: a, to: r}
  - {from: b, to: r}  # <- error
  - {from: r, to: u}
""", "combines inputs of shape [10] and shape [7]"),
    case("array_kernel_with_more_dimensions_than_the_field", H + """\
elements:
  u:
    kind: field
    shape: [10]
    tau: 100 ms
    resting_level: -5
    lateral:  # <- error
      kind: array  # <- error
      values: [[0, 1, 0], [1, 2, 1]]  # <- error
""", "dimension"),
    case("kernel_sigma_list_longer_than_the_field_dimensions", H + """\
elements:
  u:
    kind: field
    shape: [10, 10]
    tau: 100 ms
    resting_level: -5
    lateral:  # <- error
      kind: gauss  # <- error
      sigma: [1, 2, 3]  # <- error
""", "sigma"),
    case("array_kernel_with_non_numeric_values", H + """\
elements:
  u:
    kind: field
    shape: [10]
    tau: 100 ms
    resting_level: -5
    lateral:  # <- error
      kind: array  # <- error
      values: abc  # <- error
""", "values"),
    # ---- couplings -----------------------------------------------------------------------------
    case("pipeline_and_shorthands_together", H + """\
elements:
  b: {kind: boost, amplitude: 1}
  u: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - {from: b, to: u, gain: 2, pipeline: [{gain: 3}]}  # <- error
""", "either `pipeline` or the shorthands"),
    case("border_without_kernel", H + """\
elements:
  b: {kind: boost, amplitude: 1}
  u: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - {from: b, to: u, border: cyclic}  # <- error
""", "`border` belongs to `kernel`"),
    case("pipeline_step_with_border_but_no_kernel", H + """\
elements:
  b: {kind: boost, amplitude: 1}
  u: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - from: b
    to: u
    pipeline:
      - {gain: 2, border: cyclic}  # <- error
""", "`border` belongs to a `kernel` step"),
    case("algebraic_loop_gain_to_gain", H + """\
elements:
  g: {kind: gain, factor: 2}  # <- error
  h: {kind: gain, factor: 2}  # <- error
couplings:
  - {from: g, to: h}  # <- error
  - {from: h, to: g}  # <- error
""", "algebraic loop", "g", "h"),
    case("unstable_dt_over_tau_of_2", H + """\
elements:
  u:  # <- error
    kind: field
    tau: 10 ms  # <- error
    resting_level: -5
""", "dt/tau", "diverges"),
    case("hebbian_learning_rate_too_fast_for_dt", H + """\
elements:
  pre: {kind: field, shape: [3], tau: 100 ms, resting_level: 1}
  post: {kind: field, shape: [4], tau: 100 ms, resting_level: 1}
  w: {kind: hebbian, pre_shape: [3], post_shape: [4], learning_rate: 200 /s}  # <- error
couplings:
  - {from: pre, to: w, slot: pre}
  - {from: post, to: w, slot: post}
""", "learning_rate", "diverges"),
    # ---- initial state -------------------------------------------------------------------------
    case("initial_and_initial_file_together", H + """\
elements:
  u:  # <- error
    kind: field  # <- error
    tau: 100 ms
    resting_level: -5
    initial: 0  # <- error
    initial_file: x.npy  # <- error
""", "`initial` or `initial_file`, not both"),
    case("missing_initial_file", H + """\
elements:
  u:
    kind: field
    shape: [10]
    tau: 100 ms
    resting_level: -5
    initial_file: x.npy  # <- error
""", "cannot read initial state `x.npy`"),
    case("initial_file_of_wrong_shape", H + """\
elements:
  u:
    kind: field
    shape: [10]
    tau: 100 ms
    resting_level: -5
    initial_file: x.npy  # <- error
""", "has shape [7]", "shape [10]", x_npy=_save(np.zeros(7))),
    case("initial_file_of_text_values", H + """\
elements:
  u:
    kind: field
    shape: [2]
    tau: 100 ms
    resting_level: -5
    initial_file: x.npy  # <- error
""", "initial state `x.npy`", x_npy=_save(np.array(["a", "b"]))),
    # ---- parameters ----------------------------------------------------------------------------
    case("unknown_parameter_x", H + """\
elements:
  u:
    kind: field
    tau: 100 ms
    resting_level: ${x}  # <- error
""", "unknown parameter `x`"),
    case("unknown_parameter_suggests_a_close_name", H + """\
parameters:
  tau_u: 100 ms
elements:
  u:
    kind: field
    tau: ${tau}  # <- error
    resting_level: -5
""", "unknown parameter `tau`", "did you mean `tau_u`"),
    case("parameter_cycle", H + """\
parameters:
  a: ${b}  # <- error
  b: ${a}  # <- error
""", "cycle", "a -> b"),
    case("duration_times_duration", H + """\
parameters:
  tau: 100 ms
elements:
  u:
    kind: field
    tau: ${tau * tau}  # <- error
    resting_level: -5
""", "cannot multiply two durations"),
    case("duration_plus_plain_number", H + """\
parameters:
  tau: 100 ms
elements:
  u:
    kind: field
    tau: ${tau + 1}  # <- error
    resting_level: -5
""", "cannot add or subtract a duration and a plain number"),
    case("function_call_in_an_expression", H + """\
parameters:
  h: 5
elements:
  u:
    kind: field
    tau: 100 ms
    resting_level: ${abs(h)}  # <- error
""", "not allowed in a parameter expression"),
    case("flow_mapping_with_unquoted_parameter", H + """\
parameters:
  g: 2
elements:
  b: {kind: boost, amplitude: 1}
  u: {kind: field, tau: 100 ms, resting_level: -5}
couplings:
  - {from: b, to: u, gain: ${g}}  # <- error
""", "YAML syntax error", hint='quote parameter references: gain: "${name}"'),
    # ---- modules -------------------------------------------------------------------------------
    case("module_parameter_that_does_not_exist", H + """\
modules:
  m:
    file: mod.yaml
    parameters: {restng: -3}  # <- error
""", "module `m` has no parameter `restng`", hint="did you mean `resting`", mod_yaml=MODULE_WITH_PORTS),
    case("unknown_template_suggests_memory", H + """\
templates:
  memory:
    elements:
      x: {kind: field, tau: 100 ms, resting_level: -5}
modules:
  m: {template: memroy}  # <- error
""", "unknown template `memroy`", hint="did you mean `memory`"),
    case("templates_not_a_mapping", H + """\
templates: [memory]  # <- error
modules:
  m: {template: memory}
""", "templates"),
    case("coupling_into_an_internal_element_of_a_module", H + """\
elements:
  b: {kind: boost, amplitude: 1}
modules:
  m: {file: mod.yaml}
couplings:
  - {from: b, to: m.x}  # <- error
""", "`m.x` is internal to module `m`", hint="inp", mod_yaml=MODULE_WITH_PORTS),
    case("coupling_from_an_internal_element_of_a_module", H + """\
elements:
  r: {kind: field, shape: [10], tau: 100 ms, resting_level: -5}
modules:
  m: {file: mod.yaml}
couplings:
  - {from: m.x, to: r}  # <- error
""", "`m.x` is internal to module `m`", "output_port", hint="out", mod_yaml=MODULE_WITH_PORTS),
    case("reaching_through_two_modules", H + """\
elements:
  b: {kind: boost, amplitude: 1}
modules:
  m: {file: outer.yaml}
couplings:
  - {from: b, to: m.n.inp}  # <- error
""", "reaches through more than one module", outer_yaml="modules:\n  n: {file: mod.yaml}\n", mod_yaml=MODULE_WITH_PORTS),
    case("feeding_a_modules_own_input_port_from_inside", H + """\
modules:
  m: {file: mod.yaml}
""", "only the including file can feed it", mod_yaml="""\
elements:
  inp: {kind: input_port}
  b: {kind: boost, amplitude: 1}
couplings:
  - {from: b, to: inp}  # <- error
"""),
    case("error_inside_a_module_file_points_into_it", H + """\
modules:
  m: {file: sub/mod.yaml}
""", "unknown key `resting_levl`", hint="did you mean `resting_level`", sub__mod_yaml="""\
elements:
  x:
    kind: field
    tau: 100 ms
    resting_levl: -5  # <- error
"""),
    case("missing_module_file", H + """\
modules:
  m:
    file: sub/nothere.yaml  # <- error
""", "cannot load `sub/nothere.yaml`"),
    case("include_cycle_between_two_files", H + """\
modules:
  a: {file: a.yaml}
""", "include cycle", "a.yaml", a_yaml="""\
modules:
  back:
    file: main.yaml  # <- error
"""),
    case("module_including_itself", H + """\
modules:
  me:
    file: main.yaml  # <- error
""", "include cycle"),
    # ---- whole files ---------------------------------------------------------------------------
    case("empty_file", "", "the file is empty", where="main.yaml"),
    case("top_level_not_a_mapping", """\
- name: t  # <- error
- dt: 20 ms
""", "must be a mapping"),
    case("yaml_bad_indentation", H + """\
elements:
  u:
    kind: field
   tau: 100 ms  # <- error
    resting_level: -5
""", "YAML syntax error", hint="indentation"),
    case("control_character_in_the_file", H + """\
elements:
  u:
    kind: field
    description: ring the bell \x07 here  # <- error
    tau: 100 ms
    resting_level: -5
""", "character"),
    # ---- overrides and presets -----------------------------------------------------------------
    case("override_of_a_nonexistent_parameter", H + """\
parameters:
  a: 1
elements:
  u: {kind: field, tau: 100 ms, resting_level: -5}
""", "`nope` names no parameter", args=("-p", "nope=1"), where="<command line>: -p nope=1"),
    case("override_of_an_element_attribute_typo_suggests_beta", H + """\
elements:
  u: {kind: field, tau: 100 ms, resting_level: -5}
""", "bta", hint="did you mean `beta`", args=("-p", "u.sigmoid.bta=50"), where="<command line>: -p u.sigmoid.bta=50"),
    case("override_with_a_value_of_the_wrong_kind", H + """\
elements:
  u: {kind: field, tau: 100 ms, resting_level: -5}
""", "tau", "cannot read 'fast' as a duration", args=("-p", "u.tau=fast"), where="<command line>: -p u.tau=fast"),
    case("override_without_a_value", H + """\
elements:
  u: {kind: field, tau: 100 ms, resting_level: -5}
""", "is not an assignment", args=("-p", "u.tau"), where="<command line>: -p u.tau"),
    case("override_value_with_a_control_character", H + """\
parameters:
  a: 1
""", "character", args=("-p", "a=\x1b"), where="<command line>: -p a=\x1b"),
    case("preset_with_an_unknown_key", H + """\
parameters:
  a: 1
""", "unknown key `parameter` in preset", args=("--preset", "preset.yaml"), preset_yaml="""\
name: p
parameter:  # <- error
  a: 2
"""),
    case("preset_key_typo_suggests_parameters", H + """\
parameters:
  a: 1
""", "unknown key `parameter`", hint="did you mean `parameters`", args=("--preset", "preset.yaml"), preset_yaml="""\
parameter:  # <- error
  a: 2
"""),
    case("preset_not_a_mapping", H + """\
parameters:
  a: 1
""", "a preset is a mapping", args=("--preset", "preset.yaml"), preset_yaml="""\
- a  # <- error
- b
"""),
    case("preset_value_for_an_unknown_parameter", H + """\
parameters:
  a: 1
""", "`b` names no parameter", args=("--preset", "preset.yaml"), preset_yaml="""\
parameters:
  b: 2  # <- error
"""),
    case("preset_with_a_yaml_syntax_error", H + """\
parameters:
  a: 1
""", "YAML syntax error", args=("--preset", "preset.yaml"), preset_yaml="""\
parameters:
  a: [1, 2  # <- error
  b: 3  # <- error
"""),
]

assert len({c.id for c in CASES}) == len(CASES), "case ids must be unique"
assert len(CASES) >= 40


def _check_case(c: Case, result, root: Path) -> None:
    """The assertions every malformed case must pass (shared by the in-process and subprocess runs)."""
    assert_clean_exit(result, 1)
    diagnostics = parse_diagnostics(result.output)
    errors = [d for d in diagnostics if d.severity == "error"]
    assert errors, f"no `FILE:LINE:COL: error:` line in:\n{result.output}"
    marked_file, lines = c.marked()
    if c.where is not None:
        at = [d for d in errors if d.file == c.where and d.line is None]
        wanted = c.where
    else:
        assert marked_file is not None, f"{c.id}: no `{MARK}` marker and no `where`"
        at = [d for d in errors if d.line is not None and same_file(d.file, root / marked_file, root) and d.line in lines]
        wanted = f"{marked_file} line {' or '.join(map(str, sorted(lines)))}"
        for d in at:
            assert d.column is not None and d.column >= 1, str(d)
    assert at, f"no error at {wanted}; reported:\n" + "\n".join(map(str, errors))
    specific = [d for d in at if all(p in d.message for p in c.phrases) and c.hint in d.hint]
    assert specific, (
        f"no error at {wanted} says {list(c.phrases)}" + (f" with hint {c.hint!r}" if c.hint else "") + "; reported there:\n" + "\n".join(map(str, at))
    )


@pytest.mark.parametrize("c", CASES, ids=[c.id for c in CASES])
def test_malformed_architecture_is_reported_at_its_line(c: Case, tmp_path: Path) -> None:
    write_tree(tmp_path, c.files)
    result = invoke(["validate", "main.yaml", *c.args], cwd=tmp_path)
    _check_case(c, result, tmp_path)


SUBPROCESS_CASES = [
    "typo_key_suggests_resting_level",
    "include_cycle_between_two_files",
    "yaml_bad_indentation",
    "shape_mismatch_1d_into_2d",
    "override_of_a_nonexistent_parameter",
    "empty_file",
    "initial_file_of_wrong_shape",
]


def _dfc_command() -> list[str]:
    script = Path(sys.executable).with_name("dfc")
    return [str(script)] if script.exists() else [sys.executable, "-m", "dfc.cli.main"]


class _Completed:
    """A subprocess result shaped like a CliRunner result."""

    def __init__(self, proc: subprocess.CompletedProcess):
        self.exit_code = proc.returncode
        self.output = proc.stdout + proc.stderr
        self.exception = None


@pytest.mark.parametrize("case_id", SUBPROCESS_CASES)
def test_malformed_architecture_in_a_real_process_exits_1_without_traceback(case_id: str, tmp_path: Path) -> None:
    c = next(c for c in CASES if c.id == case_id)
    write_tree(tmp_path, c.files)
    proc = subprocess.run([*_dfc_command(), "validate", "main.yaml", *c.args], cwd=tmp_path, capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, proc.stderr
    _check_case(c, _Completed(proc), tmp_path)


# ------------------------------------------------------------------------------------------------
# Beyond single mistakes


def test_several_errors_in_one_file_are_all_reported_in_one_run(run_validate) -> None:
    text = H + """\
elements:
  u: {kind: field, tau: 100 ms, resting_levl: -5}  # <- error
  v: {kind: feld, tau: 100 ms, resting_level: -5}  # <- error
  w: {kind: field, tau: -1 ms, resting_level: -5}  # <- error
  s: {kind: gauss_input, shape: [10], center: 5, sigma: 0}  # <- error
  x: {kind: field, tau: 100 ms, resting_level: "${nothing}"}  # <- error
couplings:
  - {from: missing, to: w}  # <- error
"""
    result, diagnostics = run_validate({"main.yaml": text})
    assert_clean_exit(result, 1)
    expected = {i for i, line in enumerate(text.splitlines(), start=1) if MARK in line}
    reported = {d.line for d in diagnostics if d.severity == "error"}
    assert expected <= reported, f"lines {sorted(expected - reported)} not reported:\n{result.output}"


def test_errors_in_two_files_of_one_architecture_are_both_reported(run_validate, tmp_path: Path) -> None:
    result, diagnostics = run_validate(
        {
            "main.yaml": H + "modules:\n  m: {file: mod.yaml}\nelements:\n  u: {kind: field, tau: 100 ms, resting_levl: -5}\n",
            "mod.yaml": "elements:\n  x: {kind: feild, tau: 100 ms, resting_level: -5}\n",
        }
    )
    assert_clean_exit(result, 1)
    files = {Path(d.file).name for d in diagnostics if d.severity == "error" and d.line}
    assert files == {"main.yaml", "mod.yaml"}, result.output


def test_validating_several_files_reports_each_and_fails_if_any_fails(tmp_path: Path) -> None:
    write_tree(
        tmp_path,
        {
            "good.yaml": H + "elements:\n  u: {kind: field, tau: 100 ms, resting_level: -5}\n",
            "bad.yaml": H + "elements:\n  u: {kind: field, tau: 100 ms, resting_levl: -5}\n",
        },
    )
    result = invoke(["validate", "good.yaml", "bad.yaml"], cwd=tmp_path)
    assert_clean_exit(result, 1)
    assert "good.yaml: valid" in result.output
    assert any(d.file == "bad.yaml" and d.line == 4 for d in parse_diagnostics(result.output)), result.output


@pytest.mark.parametrize("tau_ms, ratio", [(30, "0.667"), (20, "1"), (10.05, "1.99")])
def test_coarse_dt_over_tau_is_a_warning_and_exits_0(run_validate, tau_ms: float, ratio: str) -> None:
    result, diagnostics = run_validate({"main.yaml": H + f"elements:\n  u: {{kind: field, tau: {tau_ms} ms, resting_level: -5}}\n"})
    assert_clean_exit(result, 0)
    assert not [d for d in diagnostics if d.severity == "error"], result.output
    warnings = [d for d in diagnostics if d.severity == "warning"]
    assert any(d.line == 4 and f"dt/tau = {ratio}" in d.message for d in warnings), result.output
    assert "main.yaml:4:3: warning:" in result.output


def test_fine_dt_over_tau_gives_no_warning(run_validate) -> None:
    result, diagnostics = run_validate({"main.yaml": H + "elements:\n  u: {kind: field, tau: 40 ms, resting_level: -5}\n"})
    assert_clean_exit(result, 0)
    assert not [d for d in diagnostics if "dt/tau" in d.message], result.output


@pytest.mark.parametrize("tau_ms", [10, 5])
def test_dt_over_tau_of_2_or_more_is_an_error(run_validate, tau_ms: int) -> None:
    result, diagnostics = run_validate({"main.yaml": H + f"elements:\n  u: {{kind: field, tau: {tau_ms} ms, resting_level: -5}}\n"})
    assert_clean_exit(result, 1)
    assert any(d.severity == "error" and d.line == 4 and "diverges" in d.message for d in diagnostics), result.output


def test_json_output_is_a_list_of_located_diagnostics(tmp_path: Path) -> None:
    write_tree(
        tmp_path,
        {"main.yaml": H + "elements:\n  u: {kind: field, tau: 100 ms, resting_levl: -5}\n  v: {kind: feild, tau: 100 ms, resting_level: -5}\n"},
    )
    result = invoke(["validate", "--json", "main.yaml"], cwd=tmp_path)
    assert_clean_exit(result, 1)
    items = json.loads(result.output)
    assert isinstance(items, list) and items
    for item in items:
        assert {"file", "line", "column", "severity", "message"} <= set(item), item
        assert item["severity"] in ("error", "warning")
        assert isinstance(item["line"], int) and isinstance(item["column"], int)
    located = {(i["file"], i["line"], i["severity"]) for i in items}
    assert ("main.yaml", 4, "error") in located and ("main.yaml", 5, "error") in located, items
    assert any("did you mean `resting_level`" in i.get("hint", "") for i in items), items


def test_json_output_of_a_valid_file_with_a_warning_exits_0(tmp_path: Path) -> None:
    write_tree(tmp_path, {"main.yaml": H + "elements:\n  u: {kind: field, tau: 30 ms, resting_level: -5}\n"})
    result = invoke(["validate", "--json", "main.yaml"], cwd=tmp_path)
    assert_clean_exit(result, 0)
    items = json.loads(result.output)
    assert [(i["severity"], i["line"], i["column"]) for i in items] == [("warning", 4, 3)], items
    assert "dt/tau" in items[0]["message"]


def test_json_output_of_several_files_is_one_list(tmp_path: Path) -> None:
    write_tree(
        tmp_path,
        {
            "a.yaml": H + "elements:\n  u: {kind: field, tau: 100 ms, resting_levl: -5}\n",
            "b.yaml": H + "elements:\n  u: {kind: feild, tau: 100 ms, resting_level: -5}\n",
        },
    )
    result = invoke(["validate", "--json", "a.yaml", "b.yaml"], cwd=tmp_path)
    assert_clean_exit(result, 1)
    items = json.loads(result.output)
    assert {i["file"] for i in items} == {"a.yaml", "b.yaml"}, items


def test_duplicate_key_names_both_lines(run_validate) -> None:
    result, diagnostics = run_validate(
        {"main.yaml": H + "elements:\n  u: {kind: field, tau: 100 ms, resting_level: -5}\n  v: {kind: boost, amplitude: 1}\n  u: {kind: boost, amplitude: 2}\n"}
    )
    assert_clean_exit(result, 1)
    dup = [d for d in diagnostics if "duplicate key `u`" in d.message]
    assert len(dup) == 1 and dup[0].line == 6, result.output
    assert "line 4" in dup[0].hint, dup[0]


def test_override_naming_a_module_does_not_suggest_that_same_name(tmp_path: Path) -> None:
    """`-p m=1` where `m` is a module: the hint must not be "did you mean `m`?" (it is `m`)."""
    write_tree(tmp_path, {"main.yaml": H + "modules:\n  m: {file: mod.yaml}\n", "mod.yaml": MODULE_WITH_PORTS})
    result = invoke(["validate", "main.yaml", "-p", "m=1"], cwd=tmp_path)
    assert_clean_exit(result, 1)
    errors = [d for d in parse_diagnostics(result.output) if d.severity == "error"]
    assert errors, result.output
    for d in errors:
        assert "did you mean `m`" not in d.hint, f"self-suggestion: {d}"


def test_model_level_error_names_the_element_once(run_validate) -> None:
    """An error about the element as a whole reads "element `u`: give ...", not "element `u`: `u`: give ..."."""
    result, diagnostics = run_validate(
        {"main.yaml": H + "elements:\n  u: {kind: field, tau: 100 ms, resting_level: -5, initial: 0, initial_file: x.npy}\n"}
    )
    assert_clean_exit(result, 1)
    [d] = [d for d in diagnostics if "not both" in d.message]
    assert "`u`: `u`" not in d.message, str(d)
