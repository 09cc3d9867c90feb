"""Stack alignment of the vectorised kernels.

The System V ABI aligns the stack to 16 bytes only. The kernels' vector loops use all
32 AVX-512 registers and spill the rest (per-strip constants, accumulators) to the stack,
and LLVM writes these 64-byte spills with unaligned moves into a frame that is aligned as
the caller's happens to be. Where the frame sits at 16 modulo 32, each spill straddles two
cache lines and the loads that read it back soon after cannot be served from the store
buffer: on this machine's Zen 4 transient FASTSIM then ran at one of two speeds per
process (1.65-1.72 or 2.02-2.10 us per 25 x 25 step), fixed by where the process's stack
began (environment size, address randomisation). ``align_stack()`` at the top of a kernel
makes LLVM realign that kernel's frame to 64 bytes in its prologue (the ``alignstack``
function attribute; one ``and`` of the stack pointer per call), so its spills are aligned
whatever the caller's stack (docs/dynamics.md, "Speed of the kernels").
"""

from __future__ import annotations

from numba import types
from numba.extending import intrinsic

FRAME_ALIGNMENT = 64      # bytes: one cache line, the width of an AVX-512 register


@intrinsic
def align_stack(typingctx):
    """Realign the frame of the kernel that calls this to FRAME_ALIGNMENT bytes (LLVM's
    ``alignstack`` attribute on the calling function; no code at the call itself)."""

    def codegen(context, builder, signature, args):
        attributes = builder.function.attributes
        attributes.alignstack = FRAME_ALIGNMENT
        # llvmlite writes a function's attributes only when its set of named ones is not
        # empty (alignstack is kept apart from it): add one that changes no code
        # generation of the body, the request for an unwind table
        attributes.add("uwtable")
        return context.get_dummy_value()

    return types.void(), codegen
