"""The superficial-velocity protocol: steps up from well below U_mf to several U_mf, then
down again, each held for a fixed time, joined by short linear ramps.

The inlet patch of ``0/U`` carries the protocol as an OpenFOAM ``uniformFixedValue`` table
(``tableFile``: ``constant/inletVelocityTable``), so the fluid solver follows it from its own
dictionaries and the particle side needs no hook.
Each step is held long enough for dP to settle; ``analysis.StepRecord.drift`` checks that
afterwards for every step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class VelocityStep:
    """One held velocity: U [m/s] superficial, held over [t_start, t_end] [s] (the ramp into
    it ends at t_start), branch 'up' or 'down'."""

    U: float
    t_start: float
    t_end: float
    branch: str


class Schedule:
    """Velocity steps U_i = factor_i * u_ref, each after a ramp of `ramp` seconds.

    factors_up, factors_down: sequences of U/u_ref (> 0), applied in order;
    u_ref [m/s] the reference (predicted) minimum fluidisation velocity;
    hold_fixed, hold_fluid [s]: hold time of steps with factor < 1 and >= 1;
    ramp [s]: linear ramp between steps; t0 [s]: start of the first ramp (gas off before).
    """

    def __init__(self, factors_up, factors_down, u_ref: float, hold_fixed: float,
                 hold_fluid: float, ramp: float, t0: float = 0.0):
        for name, value in (("u_ref", u_ref), ("hold_fixed", hold_fixed), ("hold_fluid", hold_fluid)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if not (math.isfinite(ramp) and ramp >= 0):
            raise ValueError(f"ramp must be finite and >= 0 [s], got {ramp!r}")
        if not (math.isfinite(t0) and t0 >= 0):
            raise ValueError(f"t0 must be finite and >= 0 [s], got {t0!r}")
        factors = [(float(f), "up") for f in factors_up] + [(float(f), "down") for f in factors_down]
        if not factors:
            raise ValueError("factors_up and factors_down are both empty: no velocity step")
        if any(not (math.isfinite(f) and f > 0) for f, _ in factors):
            raise ValueError(f"every velocity factor must be finite and > 0, got {factors!r}")
        self.u_ref = float(u_ref)
        self.t0 = float(t0)
        self.ramp = float(ramp)
        steps = []
        t = self.t0
        for f, branch in factors:
            t_start = t + self.ramp
            t_end = t_start + (hold_fixed if f < 1.0 else hold_fluid)
            steps.append(VelocityStep(U=f * self.u_ref, t_start=t_start, t_end=t_end, branch=branch))
            t = t_end
        self.steps = tuple(steps)

    @property
    def t_end(self) -> float:
        """End of the last step [s]."""
        return self.steps[-1].t_end

    def velocity(self, t):
        """Superficial inlet velocity at time(s) t [m/s], as the solver's table gives it."""
        times, values = self.table()
        return np.interp(np.asarray(t, dtype=float), times, values)

    def table(self):
        """(times [s], U [m/s]) of the piecewise-linear inlet table, starting from U = 0."""
        times = [0.0] if self.t0 == 0.0 else [0.0, self.t0]
        values = [0.0] * len(times)
        for step in self.steps:
            if self.ramp > 0.0:
                times.append(step.t_start)
                values.append(step.U)
            else:  # a jump: repeat the time so the table steps
                times.extend([step.t_start, step.t_start])
                values.extend([values[-1], step.U])
            times.append(step.t_end)
            values.append(step.U)
        return np.asarray(times), np.asarray(values)

    def foam_table(self) -> str:
        """The inlet table as OpenFOAM reads it from a ``tableFile``: a list of
        ``(time [s] (0 0 U [m/s]))`` rows (vertical flow)."""
        times, values = self.table()
        rows = "\n".join(f"    ({t:.10g} (0 0 {u:.10g}))" for t, u in zip(times, values))
        # hold the last value beyond the end so a solver step past t_end stays defined
        rows += f"\n    ({self.t_end * 2.0 + 1.0:.10g} (0 0 {values[-1]:.10g}))"
        return f"(\n{rows}\n)\n"


INLET_TABLE = Path("constant") / "inletVelocityTable"


def write_inlet_table(case_dir, schedule: Schedule) -> Path:
    """Write the schedule to ``case_dir/constant/inletVelocityTable`` (atomically), the file
    the inlet of ``0/U`` reads as its ``tableFile``; returns the file.

    The table lives outside 0/U so that the solver's time directories carry only its name:
    written inline it is a list of lists, which ParaView's OpenFOAM reader cannot parse in a
    binary field file (one "Discarding nested list data" warning per row)."""
    case_dir = Path(case_dir)
    u_file = case_dir / "0" / "U"
    if "inletVelocityTable" not in u_file.read_text():
        raise ValueError(f"{u_file}: the inlet does not read constant/inletVelocityTable "
                         "(uniformValue tableFile; uniformValueCoeffs { file "
                         '"$FOAM_CASE/constant/inletVelocityTable"; })')
    path = case_dir / INLET_TABLE
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("// inlet velocity: (time [s] (Ux Uy Uz) [m/s]), written by "
                   "coupler.fluidised_bed.schedule\n" + schedule.foam_table())
    tmp.replace(path)
    return path
