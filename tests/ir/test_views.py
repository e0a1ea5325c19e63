"""Symbolic views (dfc/ir/views.py): the layout derived from a view's text is the layout NumPy gives the same
view of the real buffer (offset, shape and strides in elements)."""

from __future__ import annotations

import numpy as np
import pytest

from dfc.ir.ops import Buffer, Role, View
from dfc.ir.plan import Plan
from dfc.ir.views import Resolver, Unresolvable


def _plan() -> Plan:
    buffers = {"U_g0": Buffer((2, 3, 10), Role.STATE), "W_h": Buffer((2, 4, 5), Role.STATE), "m": Buffer((2, 6), Role.SCRATCH, boolean=True)}
    return Plan("t", "t.yaml", 1.0, 2, np.dtype(np.float32), buffers, {"u_a": ("U_g0", "[:, 1]")}, [("Wf_h", View("W_h.reshape(2, 4, 5, 1)"))],
                {"P": np.ones((1, 3, 1))}, {"o_sum": "u_a"}, [], {}, {})


def _numpy_layout(view: np.ndarray, base: np.ndarray) -> tuple:
    item = view.itemsize
    offset = (view.__array_interface__["data"][0] - base.__array_interface__["data"][0]) // item
    return offset, view.shape, tuple(s // item if n != 1 else 0 for s, n in zip(view.strides, view.shape))


@pytest.mark.parametrize("text,expr", [
    ("U_g0", lambda U, W: U),
    ("U_g0[:, 1:3]", lambda U, W: U[:, 1:3]),
    ("u_a", lambda U, W: U[:, 1]),
    ("u_a[:, None]", lambda U, W: U[:, 1][:, None]),
    ("u_a[:, 2:7]", lambda U, W: U[:, 1][:, 2:7]),
    ("U_g0[..., None]", lambda U, W: U[..., None]),
    ("U_g0[:, 2, None, None]", lambda U, W: U[:, 2, None, None]),
    ("U_g0.transpose((0, 2, 1))[:, :, None]", lambda U, W: U.transpose((0, 2, 1))[:, :, None]),
    ("Wf_h", lambda U, W: W.reshape(2, 4, 5, 1)),
    ("W_h.reshape(2, 20)", lambda U, W: W.reshape(2, 20)),
    ("u_a.reshape(2, 1, 10)", lambda U, W: U[:, 1].reshape(2, 1, 10)),
    ("o_sum", lambda U, W: U[:, 1]),
    ("W_h.T", lambda U, W: W.T),
])
def test_a_views_layout_is_numpys(text, expr):
    res = Resolver(_plan())
    U, W = np.zeros((2, 3, 10), np.float32), np.zeros((2, 4, 5), np.float32)
    view = expr(U, W)
    lay = res.view(View(text))
    base = U if lay.base == "U_g0" else W
    got = (lay.offset, lay.shape, tuple(s if n != 1 else 0 for s, n in zip(lay.strides, lay.shape)))
    assert got == _numpy_layout(view, base)
    assert lay.dtype == np.float32


def test_roles_types_and_what_cannot_be_known():
    res = Resolver(_plan())
    assert res.view(View("m")).dtype == np.bool_
    assert res.view(View("P")).base == "P" and res.view(View("P")).shape == (1, 3, 1)
    with pytest.raises(Unresolvable):  # a reshape NumPy would have to copy (a column of a stack, batch 2)
        res.view(View("u_a.reshape(20)"))
    with pytest.raises(Unresolvable):  # a local of the step (an FFT's spectrum)
        res.view(View("cv_x_f"))


def test_broadcasting_gives_zero_strides():
    lay = Resolver(_plan()).view(View("u_a[:, None]"))
    assert lay.broadcast((2, 3, 10)) == (30, 0, 1)
    with pytest.raises(Unresolvable):
        lay.broadcast((2, 3, 11))


def test_numpy_view_makes_the_view_the_layout_describes():
    from dfc.ir.views import numpy_view

    U = np.arange(60, dtype=np.float32).reshape(2, 3, 10)
    for steps in ("[:, 1]", "[:, 1:3]", "[..., None]", "[:, 2, None, None]", ".transpose((0, 2, 1))[:, :, None]", ".reshape(2, 30)", ".T"):
        view = numpy_view(U, steps)
        assert np.shares_memory(view, U)
        lay = Resolver(_plan()).view(View("U_g0" + steps))
        assert _numpy_layout(view, U) == (lay.offset, lay.shape, tuple(s if n != 1 else 0 for s, n in zip(lay.strides, lay.shape)))
