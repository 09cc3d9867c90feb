"""``squeal simulate``: the nonlinear time-domain simulation of one point.

The plot module is imported only with --plot: matplotlib takes about a second to load."""

from __future__ import annotations

import json

import click

from squeal_cli.analysis.limitcycle import analyse
from squeal_cli.analysis.model import build_point_model
from squeal_cli.analysis.sound import microphones_of, point_acoustics, point_sound
from squeal_cli.analysis.timedomain import simulate as run
from squeal_cli.cli.options import case_argument, json_safe, reports_bad_input, set_option
from squeal_cli.errors import CaseError
from squeal_cli.plan import find_point, load_plan
from squeal_cli.sweep.store import write_trace

EARLY_ENDS = {"limit cycle": "the limit cycle has settled", "decay": "the vibration has decayed",
              "no growth": "the vibration has settled, not above its level after the "
                           "perturbation"}

EXAMPLE = """Example:

\b
  squeal simulate configs/cases/paper_case_a.yaml --point 16 --plot fig9.png
  squeal simulate configs/cases/paper_case_b.yaml --point 100 --json -o trace.h5
  squeal simulate configs/cases/paper_case_b.yaml --point 100 --sound-plot sound.png
"""


@click.command("simulate", epilog=EXAMPLE)
@case_argument
@set_option
@click.option("--point", "point_ref", help="The point: its index in the plan or a prefix of its id "
                                           "(needed when the case has several).")
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write the traces (HDF5).")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False),
              help="Write the time history and spectrograms (the paper's Fig. 9) as a PNG.")
@click.option("--sound-plot", "sound_plot_path", type=click.Path(dir_okay=False),
              help="Write the spectrograms of the SPL at the microphones and of the acceleration "
                   "at the sensors (the paper's Figs. 15, 16) and their one-third-octave spectra "
                   "as a PNG.")
@click.option("--json", "as_json", is_flag=True, help="Print the verdict and figures as JSON.")
@reports_bad_input
def simulate(case, sets, point_ref, output, plot_path, sound_plot_path, as_json):
    """Integrate one point in the time domain (RK4 or the exact-modal integrator, as the
    case says; nonlinear Hertz and creep forces, Eqs. 17-21) from its steady state after
    the perturbation, and say whether it squeals: frequency, growth rate and the axial and
    radial wheel vibration levels; then the vibration at the sensors, the wheel's sound
    power and the sound pressure level at the microphones (output.sensors,
    output.microphones; docs/sound.md).
    """
    plan = load_plan(case, sets)
    if point_ref is None and len(plan.points) > 1:
        raise CaseError.single(case, f"the case has {len(plan.points)} points: choose one with "
                                     f"--point (an index or an id prefix; see squeal plan)")
    point = find_point(plan, point_ref) if point_ref else plan.points[0]
    model = build_point_model(plan.loaded, point.case)
    try:
        trace = run(model, point.case)
    except ValueError as exc:
        raise CaseError.single(case, str(exc)) from None
    td = point.case.analysis.time_domain
    result = analyse(trace, model.V0, td.perturbation.start_s + td.perturbation.duration_s)
    sound, why = point_sound(plan.loaded, point.case, model, trace)
    summary = {**result.as_dict(), "point_id": point.point_id, "wall_s": trace.wall_s,
               "steps": trace.steps, "dt_s": trace.dt, "stop_rule": trace.stop_rule,
               "stop_time_s": trace.steps * trace.dt, "warning": trace.warning,
               "sound": sound.as_record() if sound is not None else {"reason": why}}
    if trace.warning:
        click.echo(f"warning: {trace.warning}", err=True)
    if output:
        write_trace(output, point, trace, summary)
    if plot_path:
        from squeal_cli.report.timehistory import plot_time_history
        label = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                          for k, v in point.overrides.items())
        plot_time_history(plot_path, trace, model.V0,
                          f"{plan.loaded.name}, point {point.index}: {label}\n{result.status} "
                          f"({result.reason}), {result.freq_hz:.0f} Hz, axial {result.axial_db:.0f} dB, "
                          f"radial {result.radial_db:.0f} dB re 1e-6 m/s")
    if sound_plot_path:
        if sound is None:
            raise CaseError.single(case, f"--sound-plot: {why}")
        from squeal_cli.report.sound import plot_point_sound
        acoustics, _ = point_acoustics(plan.loaded, point.case, model.wheel)
        plot_point_sound(sound_plot_path, trace, acoustics, microphones_of(point.case),
                         point.case.track.gauge_mm * 1e-3, model.wheel.rolling_radius,
                         point.case.output.ground == "rigid", sound,
                         f"{plan.loaded.name}, point {point.index}: {result.status}, "
                         f"{result.freq_hz:.0f} Hz")
    if as_json:
        click.echo(json.dumps(json_safe(summary), indent=2))
        return
    click.echo(f"{plan.loaded.name}, point {point.index} ({point.short_id}): {point.case.creep_force.law}, "
               f"{td.integrator}, {trace.steps} steps of {trace.dt:g} s "
               f"({trace.steps * trace.dt:.4g} s simulated) in {trace.wall_s:.1f} s wall time")
    if trace.stop_rule in EARLY_ENDS:
        click.echo(f"ended at {trace.steps * trace.dt:.3f} s of {td.duration_s:g} s: "
                   f"{EARLY_ENDS[trace.stop_rule]} (analysis.time_domain.stop: settled; "
                   f"'full' integrates the whole record)")
    click.echo(f"{result.status.upper()}: {result.reason}")
    note = "" if result.status == "squeal" else " (the record's dominant one: no squeal)"
    click.echo(f"  frequency        {result.freq_hz:9.1f} Hz{note}")
    click.echo(f"  growth rate      {result.growth_rate_per_s:9.2f} 1/s")
    click.echo(f"  axial  velocity  {result.axial_rms_m_s:9.4f} m/s rms, {result.axial_peak_m_s:.4f} peak, "
               f"{result.axial_db:.1f} dB re 1e-6 m/s, v/V0 {result.axial_over_V0:.4f}")
    click.echo(f"  radial velocity  {result.radial_rms_m_s:9.4f} m/s rms, {result.radial_peak_m_s:.4f} peak, "
               f"{result.radial_db:.1f} dB re 1e-6 m/s, v/V0 {result.radial_over_V0:.4f}")
    if result.time_to_limit_cycle_s is not None:
        click.echo(f"  limit cycle from {result.time_to_limit_cycle_s:.3f} s; harmonics 2f, 3f: "
                   + ", ".join(f"{h:.0f} dB" for h in result.harmonics_db))
    _echo_sound(sound, why)
    if output:
        click.echo(f"traces written to {output}")
    if plot_path:
        click.echo(f"plot written to {plot_path}")
    if sound_plot_path:
        click.echo(f"sound plot written to {sound_plot_path}")


def _echo_sound(sound, why: str) -> None:
    """The sensor, sound-power and microphone lines of the summary."""
    if sound is None:
        click.echo(f"  {why}")
        return
    for s in sound.sensors:
        click.echo(f"  sensor {s.name} ({s.direction}): {s.velocity_db:.1f} dB re 1e-6 m/s, "
                   f"{s.acceleration_db:.1f} dB re 1e-6 m/s^2")
    click.echo(f"  sound power      {sound.sound_power_db:9.1f} dB re 1 pW, "
               f"{sound.sound_power_dba:.1f} dB(A); {sound.axial_share:.0%} from axial motion")
    for m in sound.microphones:
        click.echo(f"  microphone {m.name} ({m.distance_m:g} m from the track centreline, "
                   f"{m.height_m:g} m high, {m.side} side): {m.spl_db:.1f} dB, "
                   f"{m.spl_dba:.1f} dB(A) re 2e-5 Pa")
