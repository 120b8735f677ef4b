"""Sweep exports (CSV, netCDF) and the sweep figure, on synthetic sweeps."""

import csv
import itertools

import numpy as np
import pytest
import xarray as xr

from railsim.errors import RailsimInputError
from railsim.report.plots import save_figure
from railsim.sweep.export import export_csv, export_netcdf, sweep_figure, table, to_dataset

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
K_OY = [1e6, 2e6, 5e6, 1e7, 2e7]  # [N/m]
RHO_OY = [1e3, 5e3, 1e4, 5e4]  # [N s/m]


def make_meta(grid, log=()):
    return {"parameters": list(grid), "grid": {k: list(v) for k, v in grid.items()}, "log": list(log),
            "quantities": ["linear", "nonlinear"], "method": "path", "parameter_set": "table1",
            "model_sha256": "m" * 64}


def make_row(meta, index, linear=None, nonlinear=None, frequency=None, status="ok", message=""):
    shape = [len(meta["grid"][p]) for p in meta["parameters"]]
    at = np.unravel_index(index, shape)
    params = {p: meta["grid"][p][i] for p, i in zip(meta["parameters"], at)}
    results = {"linear_critical_speed_kmh": linear, "linear_frequency_hz": frequency}
    if nonlinear is not None or status == "ok":
        results["nonlinear_critical_speed_kmh"] = nonlinear
    return {"key": f"point-{index}", "index": index, "params": params, "results": results, "status": status,
            "message": message, "seconds": 0.5 + index, "model_sha256": "m" * 64,
            "parameters_sha256": f"p{index}", "finished_at": f"2025-01-01T00:00:0{index % 10}Z"}


@pytest.fixture
def sweep_1d():
    """5 k_oy values: points 0, 1, 3 ok, point 2 failed (nonlinear missing), point 4 not computed."""
    meta = make_meta({"k_oy": K_OY}, log=["k_oy"])
    rows = [make_row(meta, 3, 250.0, 200.0, 2.5), make_row(meta, 0, 100.0, 90.0, 1.0),
            make_row(meta, 1, 150.0, 130.0, 1.5),
            make_row(meta, 2, 180.0, None, 2.0, status="failed", message="no limit cycle found")]
    return meta, rows


@pytest.fixture
def sweep_2d():
    """3 x 4 grid of (k_oy, rho_oy), all ok but point 5 failed and point 11 not computed."""
    meta = make_meta({"k_oy": K_OY[:3], "rho_oy": RHO_OY}, log=["k_oy", "rho_oy"])
    rows = []
    for index in range(11):
        if index == 5:
            rows.append(make_row(meta, index, 120.0, status="failed", message="diverged"))
        else:
            rows.append(make_row(meta, index, 100.0 + 10 * index, 90.0 + 10 * index, 2.0))
    return meta, rows


def test_table_orders_by_index_and_fills_missing_results(sweep_1d):
    meta, rows = sweep_1d
    records = table(meta, rows)
    assert [r["index"] for r in records] == [0, 1, 2, 3]
    assert list(records[0]) == ["index", "k_oy", "linear_critical_speed_kmh", "linear_frequency_hz",
                                "nonlinear_critical_speed_kmh", "status", "message", "seconds",
                                "model_sha256", "parameters_sha256", "finished_at"]
    # The failed point has no nonlinear result at all: None, not absent.
    assert records[2]["nonlinear_critical_speed_kmh"] is None
    assert records[2]["linear_critical_speed_kmh"] == 180.0
    assert records[3]["k_oy"] == 1e7


def test_csv_has_one_line_per_row(sweep_1d, tmp_path):
    meta, rows = sweep_1d
    path = export_csv(meta, rows, tmp_path / "sweep.csv")
    lines = path.read_text().splitlines()
    assert len(lines) == 1 + len(rows)  # header, then one line per computed point
    records = list(csv.DictReader(lines))
    assert records[0]["k_oy"] == "1000000.0"
    assert float(records[3]["linear_critical_speed_kmh"]) == 250.0
    assert records[2]["status"] == "failed" and records[2]["message"] == "no limit cycle found"
    assert records[2]["nonlinear_critical_speed_kmh"] == ""  # None -> empty field
    assert records[1]["parameters_sha256"] == "p1"


def test_netcdf_reopens_on_the_grid(sweep_1d, tmp_path):
    meta, rows = sweep_1d
    path = export_netcdf(meta, rows, tmp_path / "sweep.nc")
    with xr.open_dataset(path, engine="scipy") as ds:
        ds.load()
    assert dict(ds.sizes) == {"k_oy": 5}
    np.testing.assert_array_equal(ds["k_oy"].values, K_OY)
    assert ds["k_oy"].attrs["units"] == "N/m"
    assert ds["status"].values.tolist() == [1, 1, 0, 1, -1]
    # A failed point (2) keeps the linear value it has (status marks it); not computed (4) is NaN.
    linear = ds["linear_critical_speed_kmh"].values
    np.testing.assert_array_equal(np.isnan(linear), [False, False, False, False, True])
    assert linear[3] == 250.0
    assert np.isnan(ds["nonlinear_critical_speed_kmh"].values[[2, 4]]).all()
    assert ds["linear_critical_speed_kmh"].attrs["units"] == "km/h"
    assert ds["linear_frequency_hz"].attrs["units"] == "Hz"
    assert np.isnan(ds["seconds"].values[4]) and ds["seconds"].values[0] == 0.5
    assert ds.attrs["quantities"] == "linear,nonlinear" and ds.attrs["log"] == "k_oy"
    assert ds.attrs["parameter_set"] == "table1" and ds.attrs["method"] == "path"


def test_dataset_2d_places_rows_by_index(sweep_2d):
    meta, rows = sweep_2d
    ds = to_dataset(meta, rows)
    assert ds["linear_critical_speed_kmh"].dims == ("k_oy", "rho_oy")
    assert ds["linear_critical_speed_kmh"].shape == (3, 4)
    assert ds["rho_oy"].attrs["units"] == "N s/m"
    # Flat C-order index 6 is (1, 2): k_oy = 2e6, rho_oy = 1e4.
    assert ds["linear_critical_speed_kmh"].sel(k_oy=2e6, rho_oy=1e4).item() == 160.0
    assert ds["status"].values[1, 1] == 0 and ds["status"].values[2, 3] == -1
    assert ds["status"].dtype == np.int8


def test_figure_1d_and_2d_save_as_png(sweep_1d, sweep_2d, tmp_path):
    for name, (meta, rows) in (("one", sweep_1d), ("two", sweep_2d)):
        fig = sweep_figure(meta, rows)
        assert fig.axes[0].get_xscale() == "log"  # k_oy is log-swept
        path = save_figure(fig, tmp_path / f"{name}.png")
        assert path.read_bytes()[:8] == PNG_SIGNATURE


def test_figure_1d_lines_and_failed_marker(sweep_1d):
    meta, rows = sweep_1d
    fig = sweep_figure(meta, rows)
    ax = fig.axes[0]
    styles = {line.get_label(): line.get_linestyle() for line in ax.get_lines()}
    assert styles["linear critical speed"] == "-"
    assert styles["nonlinear critical speed (path)"] == "--"
    assert "failed point" in styles
    assert "linear frequency" not in " ".join(styles)  # only critical speeds are drawn
    assert "table1" in fig.get_suptitle()
    assert ax.get_xlim()[1] > K_OY[-1]  # the not-computed last point's place stays in view


def test_figure_2d_draws_one_map_per_critical_speed(sweep_2d):
    meta, rows = sweep_2d
    fig = sweep_figure(meta, rows)
    maps = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(maps) == 2  # linear and nonlinear, plus one shared colorbar
    assert maps[0].get_yscale() == "log"


def test_figure_rejects_three_parameters_and_empty_stores(sweep_1d):
    meta = make_meta({"k_oy": K_OY[:2], "rho_oy": RHO_OY[:2], "k_cy": [1e5, 2e5]})
    rows = [make_row(meta, i, 100.0, 90.0) for i in range(8)]
    with pytest.raises(RailsimInputError, match=r"sweeps 3 \(k_oy, rho_oy, k_cy\).*as CSV or netCDF"):
        sweep_figure(meta, rows)
    with pytest.raises(RailsimInputError, match="no computed points"):
        sweep_figure(sweep_1d[0], [])


@pytest.mark.parametrize("export, name", [(export_csv, "sweep.nc"), (export_netcdf, "sweep.csv"),
                                          (export_csv, "sweep.txt")])
def test_wrong_suffix_writes_nothing(sweep_1d, tmp_path, export, name):
    meta, rows = sweep_1d
    with pytest.raises(RailsimInputError, match="expected a name ending in"):
        export(meta, rows, tmp_path / name)
    assert list(tmp_path.iterdir()) == []  # neither the file nor a temporary one


def test_index_outside_grid_is_an_input_error(sweep_1d):
    meta, rows = sweep_1d
    bad = dict(rows[0], index=len(K_OY), key="stray")
    with pytest.raises(RailsimInputError, match="'stray': index 5 is outside the grid of 5 points"):
        to_dataset(meta, [*rows, bad])


def test_exports_agree_on_every_grid_point(sweep_2d, tmp_path):
    meta, rows = sweep_2d
    records = {r["index"]: r for r in table(meta, rows)}
    ds = to_dataset(meta, rows)
    for index, (i, j) in enumerate(itertools.product(range(3), range(4))):
        value = ds["nonlinear_critical_speed_kmh"].values[i, j]
        record = records.get(index)
        if record is None or record["nonlinear_critical_speed_kmh"] is None:
            assert np.isnan(value)
        else:
            assert value == record["nonlinear_critical_speed_kmh"]
            assert (record["k_oy"], record["rho_oy"]) == (ds["k_oy"].values[i], ds["rho_oy"].values[j])
