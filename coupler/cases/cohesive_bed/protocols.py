"""Settings of the cohesive-bed runs, as overrides of foam_cases/fluidisedBed/bed.json.

The dry bed's U_mf (Di Felice at the settled void fraction) is 3.4-3.7 mm/s for the small and
quick beds and 2.4 mm/s for the full one (docs/fluidised-bed.md), so Thornton's hold at
U = 0.01 m/s lies at 2.7-2.9 U_mf here (4.1 U_mf in the full bed): above U_mf, and below the
velocity at which the dry small beds show any cell with eps > 0.8 (4 U_mf). It is kept at
0.01 m/s (cohesion.hold_velocity) rather than rescaled.
"""
from __future__ import annotations

import copy

#: the K of the talk
K_SERIES = (0.0, 1.0, 5.0)

#: the rising steps of the K series: the dry protocol's, refined around U_mf (where the
#: cohesive beds break) and carried on past it, where K = 5 fluidises later; then down again
SERIES = {
    "quick": {"protocol": {"factors_up": [0.3, 0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 4.0],
                           "factors_down": [], "hold_fixed": 0.006, "hold_fluid": 0.02, "ramp": 0.001}},
    "small": {"protocol": {"factors_up": [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0, 4.0, 6.0],
                           "factors_down": [4.0, 2.0, 1.0, 0.5], "hold_fixed": 0.008, "hold_fluid": 0.03}},
    "full": {"protocol": {"factors_up": [0.2, 0.4, 0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 3.0, 4.0, 8.0],
                          "factors_down": [4.0, 1.5, 0.8, 0.4], "hold_fixed": 0.03, "hold_fluid": 0.02,
                          "ramp": 0.001}},
}

#: the quick bed twice as wide (16 dp, 4 x 4 cells of 4 dp) at the same height: room for a
#: channel beside bed that is not one (the 8 dp column lifts a K = 5 bed as one plug); only
#: the rising steps up to the hold, to keep its cost near twice the quick series'
SERIES["quick-wide"] = {"column": [0.0008, 0.0008, 0.006], "cells": [4, 4, 30], "n_particles": 9000,
                        "protocol": {"factors_up": [0.5, 1.0, 1.5, 2.0], "factors_down": [], "hold_fixed": 0.006,
                                     "hold_fluid": 0.015, "ramp": 0.001}}
#: (the full bed's fixed steps are held 30 ms, as bed.json holds them: with 5 ms the soft dry
#: bed creeps up at up to 21 % of U and its fixed-bed dP reads low, which moved its knee past
#: the K = 5 bed's; docs/cohesive-bed.md)
#: the headline bed (100,000 particles, 40 dp wide, 10 x 10 x 50 cells) on the shortest
#: protocol that still gives the knee (two rising steps on each side of U_mf) and then the
#: hold at 0.01 m/s: about a quarter of the full series' gas time, for the channel question
#: (a run of hours here: use --resume)
SERIES["full-hold"] = {"protocol": {"factors_up": [0.4, 0.8, 1.25, 2.0], "factors_down": [], "hold_fixed": 0.03,
                                    "hold_fluid": 0.015, "ramp": 0.001}}
#: the bed.json variant each series entry starts from
BASE_VARIANT = {"quick": "quick", "small": "small", "full": "full", "quick-wide": "quick", "full-hold": "full"}

#: the K = 0 identity check: the determinism check's two short velocities (CI-sized)
K0_CHECK = {"packing": {"settle_time": 0.012, "quench_time": 0.004},
            "protocol": {"factors_up": [0.6, 4.0], "factors_down": [], "hold_fixed": 0.004,
                         "hold_fluid": 0.006, "ramp": 0.001}}


def series_overrides(variant: str, K: float, preserve: str = "pull_off", law: str = "jkr",
                     hold_velocity: float | None = 0.01) -> dict:
    """bed.json overrides of one run of the K series (the cohesion block always present, so
    K = 0 runs record the same figures as the cohesive ones)."""
    if variant not in SERIES:
        raise ValueError(f"variant must be one of {sorted(SERIES)}, got {variant!r}")
    over = copy.deepcopy(SERIES[variant])
    over["cohesion"] = {"K": float(K), "preserve": preserve, "law": law, "hold_velocity": hold_velocity}
    return over
