"""A figure value that is not in the sweep is an error, not the nearest value (values match to
a relative tolerance), and a figure config naming one is refused at load.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dsac import study as S

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def _cases(values=(15.0, 15.3, 30.0)):
    import xarray as xr

    return xr.Dataset(coords={"omega": ("omega", np.asarray(values))},
                      attrs={"grid_dims": "omega", "sweep_name": "omega_cases"})


@pytest.mark.parametrize("fid, options", [("fig5_omega_15_30", {"values": [15.0, 16.0]}),
                                          ("fig2_cycle", {"value": 16.0}),
                                          ("fig12_time_series", {"values": [16.0]})])
def test_figure_value_not_in_the_sweep_is_an_error_not_the_nearest(fid, options):
    """A value not in the sweep is one line naming the figure, the value and the available
    values, not the nearest cell drawn in silence."""
    from dsac.plots import paper as F
    from dsac.plots.panels import FigureValueError

    role = {"fig2_cycle": "cycle"}.get(fid, "cases")
    with pytest.raises(FigureValueError) as e:
        F.draw(fid, {role: _cases()}, options)
    msg = str(e.value)
    assert "\n" not in msg
    assert msg == (f"figure {fid}: omega = 16 is not in sweep omega_cases; available: 15, "
                   "15.3, 30")


def test_figure_values_match_to_a_relative_tolerance():
    from dsac.plots.panels import VALUE_RTOL, cell, match_value

    grid = np.linspace(15.0, 15.6, 3)  # 15.3 from linspace need not be the decimal 15.3
    assert match_value(grid, 15.3) == 1 and match_value(grid, 15.3 * (1 + 1e-12)) == 1
    assert match_value(grid, 15.3 * (1 + 10 * VALUE_RTOL)) is None
    assert float(cell(_cases(), "omega", 15.3 + 1e-12).omega) == 15.3


def _shipped():
    import yaml

    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


@pytest.mark.parametrize("fid, key, value, allowed", [
    ("fig5_omega_15_30", "values", [15.0, 31.0], "values[1] = 31.0; allowed: a value of "
     "sweeps.omega_cases.grid.omega: 15, 15.3, 19, 25, 30, 35, 55, 60, 70, 100"),
    ("fig2_cycle", "value", 24.0,
     "value = 24.0; allowed: a value of sweeps.omega_cases.grid.omega"),
    ("fig9_ls_cases", "values", [0.9, 0.75], "values[1] = 0.75; allowed: a value of "
     "sweeps.ls_cases.grid.l_s: 1.2, 1, 0.9, 0.8, 0.73, 0.715, 0.69"),
    ("fig6_omega_55_60", "closeup", [56.0], "closeup[0] = 56.0; allowed: a value of "
     "figures.fig6_omega_55_60.options.values: 55, 60"),
])
def test_figure_value_not_in_its_sweep_is_refused_at_load(fid, key, value, allowed):
    from dsac.plots.paper import FIGURES

    cfg = _shipped()
    cfg["figures"][fid].setdefault("options", {})[key] = value
    with pytest.raises(S.ConfigError) as e:
        S.check_config(cfg, SCHEMA, FIGURES)
    assert str(e.value) == f"config error: figures.{fid}.options.{allowed}" or (
        str(e.value).startswith(f"config error: figures.{fid}.options.{allowed}"))
