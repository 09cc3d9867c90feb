"""A candidate fast transient law (issue 16, item 4), measured against exact transient theory.

Transient FASTSIM (``kernels.fastsim.fastsim_transient_midpoint``, 25 x 25) whose traction
rate sees the creepages' fast part through the patch's elastic shift stiffness instead of
Kalker's flexibilities: the rate is formed with the creepage

    c_rate = c_lag + (c - c_lag) C_el / C_jj          (j = 1 for xi, 2 for eta)

where c_lag follows the creepage c with a first-order lag of time constant
tau = k 2a / V0, and C_el = 32 sqrt(a/b) / (3 pi (2 - nu)) is the creep coefficient whose
FASTSIM flexibility 8a / (3 C G) gives the patch, shifted rigidly, the tangential stiffness
4 G sqrt(ab) / (2 - nu) of two like elastic bodies (Mindlin 1949, "Compliance of elastic
bodies in contact", J. Appl. Mech. 16; a circle's radius replaced by sqrt(ab)). A creepage
that changes slowly against the rolling time 2a / V0 sees Kalker's flexibilities (steady
FASTSIM's creep curve); a fast change sees the elastic stiffness, 0.57 times FASTSIM's on
the paper's tread, as the exact patch does before it has rolled the change out. The traction
bound (parabolic by default: with the elliptic one FASTSIM saturates too slowly, docs/
dynamics.md) and the slip are FASTSIM's; the friction coefficient and the bound take the
creepage itself. One lattice and two lag states per contact: transient FASTSIM's cost.

Not in the time-domain kernels: wired in for a trial, its limit cycles came out 5-8 dB
above exact transient theory's at deep-sliding points of the paper's cases (docs/
dynamics.md), so a small-signal match is not enough and the law was not kept. A
prototype, printed as the error map of
``scripts/bench.py dynamics`` (the paper's tread, V0 10 km/h, spin -0.07 1/m, xi 0, the
first harmonic of F2 under a 5 % lateral creepage or load oscillation, exact transient
theory on 32^2 as the reference). The normal load enters only through the patch (the lag
acts on the creepages), and the load response in partial slip is not improved by it.

    python scripts/lagged_flexibility.py [--tau-lengths 0.6] [--bound parabolic]
        [--inputs eta,load] [--etas 0.002,0.005,0.01,0.05,0.2] [--freqs 200,535,1600,3900]
        [--friction falling|constant]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench import PATCH, V0  # noqa: E402  (the tread of bench.py dynamics)

from squeal_cli.contact.compare import harmonic_response  # noqa: E402
from squeal_cli.contact.exact import TransientExact  # noqa: E402
from squeal_cli.contact.friction import FrictionLaw  # noqa: E402
from squeal_cli.contact.tangential import CreepForces, FastsimGrid, TransientFastsim  # noqa: E402
from squeal_cli.kernels.fastsim import fastsim_transient_midpoint  # noqa: E402


def elastic_creep_coefficient(a: float, b: float, nu: float) -> float:
    """C_el such that FASTSIM's flexibility 8a / (3 C_el G) gives a rigidly shifted patch
    the tangential stiffness 4 G sqrt(ab) / (2 - nu) of two like bodies (Mindlin 1949)."""
    return 32.0 * math.sqrt(a / b) / (3.0 * math.pi * (2.0 - nu))


class LaggedFlexibility(TransientFastsim):
    """Transient FASTSIM with the creepages' fast part taken through the elastic shift
    stiffness (module docstring); ``tau_lengths``: the lag's time constant in rolling times
    2a / V0."""

    def __init__(self, *args, tau_lengths: float = 0.6, **kwargs):
        super().__init__(*args, **kwargs)
        self.tau_lengths = tau_lengths
        self.lagged = (0.0, 0.0)

    def settle(self, patch, xi, eta, phi, dt, rolled_lengths=3.0):
        self.lagged = (xi, eta)
        return super().settle(patch, xi, eta, phi, dt, rolled_lengths)

    def step(self, patch, xi, eta, phi, dt):
        c = self._checked(patch, dt)
        c_el = elastic_creep_coefficient(patch.a, patch.b, patch.nu)
        lx, ly = self.lagged
        xi_rate = lx + (xi - lx) * c_el / c.C11
        eta_rate = ly + (eta - ly) * c_el / c.C22
        F1, F2, M3 = fastsim_transient_midpoint(
            patch.a, patch.b, patch.F3, xi, eta, patch.a, patch.b, patch.F3, xi_rate, eta_rate,
            patch.G, c.C11, c.C22, c.C23, phi, self.friction.code, self.friction.curve,
            self.V0, self.grid.yn, self.grid.bound == "parabolic", self.spacing, dt,
            self.traction, self.slip, self.memory)
        gain = 1.0 - math.exp(-dt * self.V0 / (self.tau_lengths * 2.0 * patch.a))
        self.lagged = (lx + gain * (xi - lx), ly + gain * (eta - ly))
        return CreepForces(float(F1), float(F2), float(M3))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tau-lengths", type=float, default=0.6)
    parser.add_argument("--bound", choices=("parabolic", "elliptic"), default="parabolic")
    parser.add_argument("--inputs", default="eta,load")
    parser.add_argument("--etas", default="0.002,0.005,0.01,0.05,0.2")
    parser.add_argument("--freqs", default="200,535,1600,3900")
    parser.add_argument("--friction", choices=("falling", "constant"), default="falling")
    args = parser.parse_args()
    friction = (FrictionLaw("falling", 0.45, 0.4, 0.6) if args.friction == "falling"
                else FrictionLaw("constant", 0.45))
    dt = 5e-6
    print(f"lagged-flexibility transient FASTSIM 25x25 ({args.bound} bound, tau "
          f"{args.tau_lengths:g} x 2a/V0) against exact transient 32x32, {args.friction} "
          f"friction: amplitude error, phase error [deg], steady error over mu F3")
    for signal in args.inputs.split(","):
        for eta in (float(x) for x in args.etas.split(",")):
            cells, steady = [], 0.0
            amplitude = max(0.05 * (eta if signal == "eta" else 1.0), 1e-5)
            for f in (float(x) for x in args.freqs.split(",")):
                fast = harmonic_response(
                    LaggedFlexibility(FastsimGrid(25, 25, args.bound), friction, V0, PATCH.a,
                                      capacity=1.3, tau_lengths=args.tau_lengths),
                    "lagged-flexibility", PATCH, 0.0, eta, -0.07, V0, dt, f, signal, amplitude)
                exact = harmonic_response(
                    TransientExact(friction, V0, PATCH.a, PATCH.b, n=32, capacity=1.1),
                    "exact-transient", PATCH, 0.0, eta, -0.07, V0, dt, f, signal, amplitude)
                ratio = fast.transfer / exact.transfer
                cells.append(f"{f:.0f} Hz {abs(ratio) * 100 - 100:+6.1f}% "
                             f"{math.degrees(np.angle(ratio)):+6.1f}°")
                mu_f3 = friction.coefficient(V0 * abs(eta)) * PATCH.F3
                steady = math.hypot(fast.steady[0] - exact.steady[0],
                                    fast.steady[1] - exact.steady[1]) / mu_f3
            print(f"{signal:<5} eta {eta:<6g} " + " | ".join(cells)
                  + f"   steady {steady * 100:.2f} %", flush=True)


if __name__ == "__main__":
    main()
