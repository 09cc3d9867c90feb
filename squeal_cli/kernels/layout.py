"""Column layout of the packed arrays that the time-domain driver hands the kernels.

The driver (``analysis.timedomain``) fills them and the kernels (``kernels.timedomain``)
read them by these names; Numba takes module-level integers as compile-time constants.

``contact`` (n_c, N_CONTACT_COLS), one row per contact point, SI units:
steady penetration [m], Hertz constant C_H [N/m^1.5], steady normal load F30 [N],
steady creepages xi0, eta0 [-] and spin phi0 [1/m], semi-axes a0, b0 at F30 [m], the
law's own steady creep forces f10, f20 [N] (Eq. 20), shear modulus G [Pa], rolling
speed V0 [m/s].

``law`` (n_c, N_LAW_COLS): the creep-law code (``kernels.timedomain.STEADY_FASTSIM``,
``POLACH``, ``TRANSIENT_FASTSIM``, ``EXACT_TRANSIENT``) and Kalker's coefficients C11,
C22, C23 of the patch.

``friction`` (1 + the curve's length): the friction kind (``kernels.friction``), then from
FRICTION_CURVE the friction curve (mu0, Polach's A, B of Eq. 21, or a table; the layout of
``kernels.friction``).

``aux`` (n_c, N_AUX): per contact point at the last evaluation: F3 [N], xi, eta [-],
penetration [m], total creep forces F1, F2 [N].

``perturb`` (N_PERTURB): contact point index, direction (0, 1, 2 in the contact frame),
force [N], start [s], duration [s], shape (0 half-sine, 1 pulse).

``transient_spec`` (n_c, N_SPEC): lattice spacing of transient FASTSIM [m], parabolic
bound (1) or elliptic (0).

``stop`` (N_STOP): the early-stop rule (analysis.time_domain.stop; ``kernels.earlystop``):
the rule (0 full record, 1 stop when settled), the steps between the samples it takes,
the level tolerance and the spread allowed between windows (ratios), a window's minimum
duration [s] and periods, the steady span's minimum fraction of the time elapsed, periods
and duration [s], the window of the level after the perturbation (start, end [s]), the
growth ratio that counts as squeal, the fraction of the level after the perturbation
that counts as decayed, the windows of the decay test, whether a decay may end the run
(1: the CEA, where it ran, found no unstable eigenvalue), the block length [s] of the
amplitudes at the CEA's other unstable frequencies and the growth (a ratio) they may
show over the steady span, the end of the record [s], the change [dB] of a level that
the drift of the steady span's halves, extrapolated to the end of the record, may make,
the change [dB] of a component's level that the growth of another unstable frequency,
extrapolated to the end of the record, may make, the number of those frequencies and
the frequencies [Hz] (up to MAX_STOP_FREQUENCIES).

``absorber`` (n_a, N_ABSORBER), one row per tuned absorber on the wheel
(``dynamics.absorber``): spring k [N/m], dashpot c [N s/m], 1/sqrt(m) [1/sqrt(kg)] and
the index of its mass-normalised coordinate among the kernel's modes; with
``absorber_shape`` (n_a, n): the wheel's mode shapes along its direction at its
attachment point over all n coordinates [1/sqrt(kg)] (zero off the wheel's modes).

``exact`` (law ``EXACT_TRANSIENT``; the integrators' optional trailing argument, omitted
otherwise): a tuple of arrays, one entry per contact point along their first axis, all on
one n x n grid size (``creep_force.exact_grid``): element centres x, y (n_c, n) [m];
``exact_params`` (n_c, N_EXACT) below; the influence spectra of ``kernels.exact.
transient_step`` (spectra and previous, (n_c, 2, px, py), the inverse (n_c, 2, n, n)); the
memory, advanced in place: tractions (n_c, 2, n, n) [Pa], friction coefficients (n_c, n, n),
last increment (n_c, 2, n, n) [Pa]; the step's outputs pressure (n_c, n, n) [Pa], shifts
(n_c, 2, n, n) [m], mu (n_c, n, n), element states (n_c, n, n, int64); and ``exact_stats``
(n_c, N_EXACT_STATS) below.

``exact_params``: element sizes dx, dy [m], the grid's half-length and half-width [m]
(the largest patch it holds), the influence coefficients (a_xx, a_yy) at offsets 0 and dx
[m/Pa], the relaxation length of local falling friction [m], the solver's tolerance and
its Newton and linear iteration limits.

``exact_stats`` (written by the kernels): steps, Newton and linear iterations summed over
them, the failure (0 none, 1 the patch outgrew the grid, 2 the solver did not converge)
and the largest ratio of the patch's semi-axes to the grid's.

A trace row: time [s], the wheel velocity (x, y, z) at each contact point, the rail's,
then the ``aux`` row of each contact point: 1 + 6 n_c + N_AUX n_c values; then, if the
caller allocates k more columns, the first k modal velocities q' (the wheel's modes come
first).
"""

COL_DELTA0 = 0
COL_C_H = 1
COL_F30 = 2
COL_XI0 = 3
COL_ETA0 = 4
COL_PHI0 = 5
COL_A0 = 6
COL_B0 = 7
COL_F10 = 8
COL_F20 = 9
COL_G = 10
COL_V0 = 11
N_CONTACT_COLS = 12

LAW_CODE = 0
LAW_C11 = 1
LAW_C22 = 2
LAW_C23 = 3
N_LAW_COLS = 4

FRICTION_KIND = 0
FRICTION_CURVE = 1

AUX_F3 = 0
AUX_XI = 1
AUX_ETA = 2
AUX_DELTA = 3
AUX_F1 = 4
AUX_F2 = 5
N_AUX = 6

PERTURB_CONTACT = 0
PERTURB_DIRECTION = 1
PERTURB_FORCE = 2
PERTURB_START = 3
PERTURB_DURATION = 4
PERTURB_SHAPE = 5
N_PERTURB = 6

SPEC_SPACING = 0
SPEC_PARABOLIC = 1
N_SPEC = 2

EX_DX = 0
EX_DY = 1
EX_HALF_LENGTH = 2
EX_HALF_WIDTH = 3
EX_DIAG = 4              # (a_xx, a_yy) at offset 0: two columns
EX_UPSTREAM = 6          # at offset dx: two columns
EX_L_REG = 8
EX_TOL = 9
EX_MAX_NEWTON = 10
EX_MAX_LINEAR = 11
N_EXACT = 12

EXS_STEPS = 0
EXS_NEWTON = 1
EXS_LINEAR = 2
EXS_FAILURE = 3
EXS_LARGEST = 4
N_EXACT_STATS = 5
EXACT_PATCH_TOO_LARGE = 1
EXACT_NOT_CONVERGED = 2

ABS_K = 0
ABS_C = 1
ABS_INV_SQRT_M = 2
ABS_INDEX = 3
N_ABSORBER = 4

STOP_RULE = 0
STOP_EVERY = 1
STOP_TOLERANCE = 2
STOP_SPREAD = 3
STOP_WINDOW = 4
STOP_WINDOW_PERIODS = 5
STOP_SPAN_FRACTION = 6
STOP_SPAN_PERIODS = 7
STOP_SPAN_MIN = 8
STOP_EARLY_START = 9
STOP_EARLY_END = 10
STOP_GROWN = 11
STOP_DECAYED = 12
STOP_DECAY_WINDOWS = 13
STOP_DECAY_ALLOWED = 14
STOP_BLOCK = 15
STOP_SECONDARY_GROWTH = 16
STOP_END = 17
STOP_DRIFT_DB = 18
STOP_SECONDARY_DB = 19
STOP_N_FREQUENCIES = 20
STOP_FREQUENCIES = 21
MAX_STOP_FREQUENCIES = 6
N_STOP = STOP_FREQUENCIES + MAX_STOP_FREQUENCIES


def trace_width(n_contacts: int, n_modal: int = 0) -> int:
    """Values in one trace row for ``n_contacts`` contact points and ``n_modal`` modal
    velocities."""
    return 1 + 6 * n_contacts + N_AUX * n_contacts + n_modal
