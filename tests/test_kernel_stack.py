"""The vectorised kernels realign their stack frames (kernels.stack): LLVM's ``alignstack``
attribute on the function, and on x86-64 the ``and`` of the stack pointer in its prologue."""

from __future__ import annotations

import platform
import re

import numpy as np
from numba import njit

from squeal_cli.kernels import fastsim
from squeal_cli.kernels.stack import FRAME_ALIGNMENT, align_stack


def _attributes(ir: str, name: str) -> str:
    """The attributes of the function whose mangled name contains ``name`` in the
    (optimised) LLVM IR ``ir``: those on its ``define`` line and in its attribute groups."""
    lines = [line for line in ir.splitlines() if line.startswith("define") and name in line
             and "cpython" not in line and "cfunc" not in line]
    assert len(lines) == 1, lines
    groups = re.findall(r"#(\d+)", lines[0].split(")")[-1])
    found = [lines[0]]
    for group in groups:
        found += re.findall(rf"^attributes #{group} = \{{(.*)\}}", ir, flags=re.M)
    return " ".join(found)


def _realigned(ir: str, name: str) -> bool:
    """Whether the function asks for its stack realigned to FRAME_ALIGNMENT bytes."""
    return bool(re.search(rf"alignstack[(=]{FRAME_ALIGNMENT}\b", _attributes(ir, name)))


def _summed(x):
    align_stack()
    total = 0.0
    for value in x:
        total += value * value
    return total


def test_align_stack_realigns_the_calling_function():
    kernel = njit(_summed)
    assert kernel(np.arange(4.0)) == 14.0
    signature = kernel.signatures[0]
    assert _realigned(kernel.inspect_llvm(signature), "_summed")
    if platform.machine() in ("x86_64", "AMD64"):
        assert re.search(rf"andq\s+\$-{FRAME_ALIGNMENT}, %rsp", kernel.inspect_asm(signature))


def test_without_it_the_frame_keeps_the_abi_alignment():
    def plain(x):
        total = 0.0
        for value in x:
            total += value * value
        return total
    kernel = njit(plain)
    kernel(np.arange(4.0))
    ir = kernel.inspect_llvm(kernel.signatures[0])
    assert "alignstack" not in _attributes(ir, "plain") and not _realigned(ir, "plain")


def test_transient_fastsim_kernels_realign_their_frames():
    """Fresh (uncached) compilations of the two functions of a transient-FASTSIM step."""
    ny, n = 4, 40
    traction, slip = np.zeros((2, ny, n)), np.zeros((ny, n))
    memory = np.zeros(fastsim.transient_memory_size(ny, n))
    yn = (np.arange(ny) + 0.5) / ny * 2.0 - 1.0
    curve = np.array([0.3, 0.3, 0.0, 0.0, 0.0])
    midpoint = njit(error_model="numpy")(fastsim.fastsim_transient_midpoint.py_func)
    midpoint(4e-3, 3e-3, 2e4, 0.0, 0.01, 4e-3, 3e-3, 2e4, 0.0, 0.01, 8e10, 4.0, 3.5, 1.5,
             0.0, 0, curve, 2.8, yn, False, 3e-4, 5e-6, traction, slip, memory)
    ir = midpoint.inspect_llvm(midpoint.signatures[0])
    assert _realigned(ir, "fastsim_transient_midpoint")
    update = njit(error_model="numpy", fastmath={"reassoc", "nsz", "contract"})(
        fastsim._patch_update.py_func)
    update(traction[0], traction[1], slip, np.zeros(7 * ny + n), 0, 3e-4, yn, 3e-3, 1.0, 1.0,
           1.0, 1e-5, 1e5, 250.0, 1e6, False, 1.0, False, True)
    ir = update.inspect_llvm(update.signatures[0])
    assert _realigned(ir, "_patch_update")
