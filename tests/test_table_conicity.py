"""ContactTable, EN 15302 equivalent conicity and the RSGEO layout."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import DATA, read_ref_csv

from railmbs.contact import (
    ContactTable,
    en15302_conicity,
    harmonic_conicity,
    read_rsgeo,
    table_conicity,
    write_rsgeo,
)
from railmbs.contact.kalker import kalker_coefficients

CASES = [f"E{k}" for k in range(1, 10)]


@pytest.mark.parametrize("case", CASES)
def test_en15302_annex_e_cases_inside_the_annex_f_band(case):
    dr = read_ref_csv(DATA / "en15302" / f"{case}_delta_r.csv")
    ref = read_ref_csv(DATA / "en15302" / f"{case}_conicity.csv")
    tg = en15302_conicity(dr["y_mm"] * 1e-3, dr["delta_r_mm"] * 1e-3, ref["amplitude_mm"] * 1e-3)
    ok = np.isfinite(tg)
    # amplitudes whose swing leaves the tabulated Delta r (ends near 6.8 mm) cannot be evaluated
    assert ok.sum() >= 40
    assert not ok[: int(np.argmin(ok))].size or ok[: int(np.argmin(ok))].all()
    band = np.minimum(0.05, 0.5 * ref["tan_gamma_e"])
    dev = tg[ok] - ref["tan_gamma_e"][ok]
    print(f"{case}: {ok.sum()}/{ok.size} amplitudes, max |deviation| {np.abs(dev).max():.4f}, "
          f"max amplitude {ref['amplitude_mm'][ok].max()} mm")
    assert np.all(np.abs(dev) <= band[ok])
    # and much closer than the band: the reference is printed to 3 decimals
    assert np.abs(dev).max() < 0.007


def test_conicity_of_a_linear_delta_r_is_exact():
    y = np.linspace(-0.01, 0.01, 201)
    lam = 0.17
    amps = np.array([1, 3, 6]) * 1e-3
    assert en15302_conicity(y, 2 * lam * y, amps) == pytest.approx(lam, rel=1e-6)
    assert harmonic_conicity(y, 2 * lam * y, amps) == pytest.approx(lam, rel=1e-6)
    # an offset (asymmetric wheelset) shifts the equilibrium but not the conicity
    assert en15302_conicity(y, 2 * lam * (y - 0.001), amps) == pytest.approx(lam, rel=1e-6)


def test_s1002_uic60_conicity(s1002_table):
    amps = np.arange(1, 7) * 1e-3
    en = table_conicity(s1002_table, amps)
    hm = table_conicity(s1002_table, amps, "harmonic")
    print("EN 15302:", np.round(en, 4), "harmonic:", np.round(hm, 4))
    assert 0.15 < en[2] < 0.20  # 3 mm: the usual range for new S1002 on UIC60 1:40
    # independent check in the profile notes: harmonic 0.379/0.233/0.185/0.166 at 1..4 mm
    assert hm[:4] == pytest.approx([0.379, 0.233, 0.185, 0.166], abs=0.004)


def test_table_interpolation_and_jumps(s1002_table):
    t = s1002_table
    i = 700
    assert np.allclose(t.row(t.y[i]), t.data[i], rtol=1e-9, atol=1e-15, equal_nan=True)
    mid = 0.5 * (t.y[i] + t.y[i + 1])
    assert np.allclose(t.row(mid), 0.5 * (t.data[i] + t.data[i + 1]), equal_nan=True)
    assert np.allclose(t.row(1.0), t.data[-1], equal_nan=True)  # clamped at the table end
    jumps = sorted(round(j.y * 1e3, 1) for j in t.jumps() if j.side == "left" and j.y > 0)
    assert jumps == pytest.approx([0.2, 4.8, 6.3], abs=0.06)  # as in the profile notes
    onset = t.flange_contact_onset(0.6)
    assert 6.0e-3 < onset["left"] < 6.5e-3
    assert onset["left"] == pytest.approx(onset["right"], abs=1e-12)
    # at the jumps the second point is (nearly) in contact
    two = t.two_point_contact(1e-5)
    assert two[np.argmin(np.abs(t.y - 0.205e-3)), 0]


def test_table_csv_has_named_columns_with_units(s1002_table, tmp_path):
    path = tmp_path / "t.csv"
    s1002_table.write_summary_csv(path)
    header = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")][0].split(",")
    for name in ("y_m", "r_left_m", "r_right_m", "delta_r_m", "contact_angle_left_rad", "contact_angle_right_rad",
                 "rail_contact_y_left_m", "rail_contact_y_right_m"):
        assert name in header
    arr = np.loadtxt(path, delimiter=",", comments="#", skiprows=len(s1002_table.description) + 2)
    assert arr.shape == (s1002_table.y.size, len(header))
    assert np.allclose(arr[:, header.index("delta_r_m")], s1002_table.delta_r(), atol=1e-12)


def test_rsgeo_round_trip(s1002_table, tmp_path):
    path = tmp_path / "RSGEO.dat"
    write_rsgeo(s1002_table, path, wheel_load=66.6e3)
    lines = path.read_text().splitlines()
    assert lines[0].startswith("#") and lines[1].startswith('"')
    back = read_rsgeo(path)
    assert np.allclose(back.y, s1002_table.y)
    assert np.allclose(back["r"], s1002_table["left_r"], rtol=1e-9)
    ct = back.to_contact_table()
    assert np.allclose(ct.delta_r(), s1002_table.delta_r(), atol=1e-12)
    assert np.allclose(ct["right_delta"], s1002_table["right_delta"], atol=1e-9)


def test_reading_the_dytsi_table_and_cross_checking_kalker():
    """The DYTSI RSGEO table (S1002/UIC60 1:40). Its C11, C22, C23 columns must follow from its
    own ellipse ratio through our Kalker interpolation (the file notes say nu ~ 0.28)."""
    t = read_rsgeo(DATA / "contact" / "rsgeo_s1002_uic60_1in40_dytsi.dat")
    assert t.y.size == 3402 and t.y[0] == pytest.approx(-0.017)
    i0 = int(np.argmin(np.abs(t.y)))
    assert t["normal_force"][i0] == pytest.approx(66661.2, abs=0.5)
    assert t["r"][i0] == pytest.approx(0.4248829, abs=1e-7)
    tread = np.abs(t.y) < 0.005
    c11, c22, c23 = kalker_coefficients(t["a"][tread] / t["b"][tread], 0.28)
    pairs = ((c11, t["c11"][tread], 0.01), (c22, t["c22"][tread], 0.005), (c23, t["c23"][tread], 0.005))
    for ours, theirs, tol in pairs:
        rel = np.abs(ours / theirs - 1)
        print("max relative difference", rel.max())
        assert rel.max() < tol
    ct = t.to_contact_table()
    assert isinstance(ct, ContactTable)
    assert ct.delta_r()[np.argmin(np.abs(ct.y))] == pytest.approx(0.0, abs=1e-12)
    # its gauge settings are not documented (contact at +6.3 mm on the wheel when centred): report only
    tg = table_conicity(ct, [3e-3])
    print("DYTSI table: equivalent conicity at 3 mm", tg[0])
    assert np.isfinite(tg[0])


def test_rsgeo_table_for_the_engine_reproduces_its_ellipses_and_geometry():
    """The RSGEO file made usable by the wheel-rail element: the relative curvatures recovered from
    the tabulated semi-axes give those semi-axes back under the tabulated normal force (Hertz), the
    contact points sit at y +- a_w and the tabulated rail height, and the rigid-contact height and
    roll put both axle ends above their contact points."""
    from railmbs.contact import rsgeo_contact_table
    from railmbs.contact.hertz import effective_modulus, hertz_coefficients, scale_coefficients

    rs = read_rsgeo(DATA / "contact" / "rsgeo_s1002_uic60_1in40_dytsi.dat")
    ct = rsgeo_contact_table(rs, E=2.1e11, nu=0.27, r0=0.425)
    assert ct.r0 == 0.425
    es = effective_modulus(2.1e11, 0.27)
    worst = 0.0
    for y in (-0.012, -0.004, 0.0, 0.003, 0.0075, 0.009):
        k = int(np.argmin(np.abs(ct.y - y)))
        for side, sgn in (("left", 1.0), ("right", -1.0)):
            j = int(np.argmin(np.abs(rs.y - sgn * ct.y[k])))
            A, B = ct[f"{side}_A"][k], ct[f"{side}_B"][k]
            a, b, _ = scale_coefficients(hertz_coefficients(A, B), A, B, rs["normal_force"][j], es)
            worst = max(worst, abs(a / rs["a"][j] - 1), abs(b / rs["b"][j] - 1))
            assert ct[f"{side}_delta"][k] == pytest.approx(rs["delta"][j], abs=1e-12)
            assert ct[f"{side}_y_track"][k] == pytest.approx(ct.y[k] + sgn * rs["a_w"][j], abs=1e-12)
            assert ct[f"{side}_z_track"][k] == pytest.approx(rs["z_contact"][j], abs=1e-12)
        h_l = ct["z"][k] + 0.425 + ct["phi"][k] * ct["left_a_w"][k]
        h_r = ct["z"][k] + 0.425 - ct["phi"][k] * ct["right_a_w"][k]
        assert h_l == pytest.approx(ct["left_z_track"][k] + ct["left_r"][k], abs=1e-12)
        assert h_r == pytest.approx(ct["right_z_track"][k] + ct["right_r"][k], abs=1e-12)
    k9 = int(np.argmin(np.abs(ct.y - 0.009)))
    assert ct["z"][k9] - ct["z"][ct.y.size // 2] > 2e-3  # the wheelset rises on the flange
    print(f"largest semi-axis round-trip error {worst:.2e}")
    assert worst < 1e-3
    with pytest.raises(ValueError, match="nu"):
        rsgeo_contact_table(rs, nu=0.6)


def test_unknown_cooperrider_table_is_refused(cooperrider):
    with pytest.raises(ValueError, match="table must be"):
        cooperrider.truck(table="kik", G=cooperrider.G_PHYSICAL)


def test_rsgeo_table_is_our_profiles_with_five_mm_more_flangeway_clearance(cooperrider):
    """Why the published model's linear speed is 21 % above our default table's (issue 16): the RSGEO
    file behaves like our S1002/UIC60 1:40 profiles with gauge minus flange-back spacing 80 mm
    (1435 / 1355 mm) instead of the nominal 75 mm (1435 / 1360). Measured (0.02 mm rows): flange
    onset 8.76 mm against the file's 8.77 (ours at 1360 mm: 6.27), the contact jumps at 7.35 and
    8.77 mm (file: 7.365 and 8.8), rolling-radius difference at 5 and 7 mm within 3.4 %, equivalent
    conicity at 6 mm 0.094 against 0.088. Our profiles at 1355 mm also jump at 2.67 mm, where the file
    is smooth; and near the centre the file's conicity is 0.028 at 1 mm, ours 0.021 at 1355 mm and
    0.37 at the nominal 1360 mm, where the contact point jumps at 0.3 mm: the truck's hunting mode is
    then the 10.5 Hz two-point mode at 94.0 m/s instead of the 4.9 Hz mode at 135.8 m/s
    (examples/contact_tables.py prints these and the linear speeds)."""
    from railmbs.contact import table_conicity

    rs = cooperrider.rsgeo_table()
    wide, nominal = (cooperrider.contact_table(2e-5, 0.0105, flange_back_spacing=fb) for fb in (1.355, 1.360))
    assert wide.flange_contact_onset()["left"] == pytest.approx(rs.flange_contact_onset()["left"], abs=0.05e-3)
    assert nominal.flange_contact_onset()["left"] < rs.flange_contact_onset()["left"] - 2e-3
    assert [round(j.y * 1e3, 2) for j in wide.jumps() if j.side == "left" and j.y > 0] == [2.67, 7.35, 8.77]
    for y in (5e-3, 6e-3, 7e-3):
        assert np.interp(y, wide.y, wide.delta_r()) == pytest.approx(np.interp(y, rs.y, rs.delta_r()), rel=0.05)
    lam_rs, lam_wide, lam_nom = (table_conicity(t, [1e-3, 6e-3]) for t in (rs, wide, nominal))
    assert lam_wide[1] == pytest.approx(lam_rs[1], rel=0.1)
    assert lam_wide[0] < 0.035 and lam_rs[0] < 0.035 and lam_nom[0] > 10 * lam_rs[0]


def test_smoothing_removes_the_rsgeo_jumps_and_row_noise():
    """The published table's contact point jumps at 7.365 and 7.805 mm (contact angle +0.025 rad in one
    0.01 mm row), and its 8-digit rows make the contact angle's slope change by a median 8 % from row to
    row. Smoothed with a 0.1 mm Gaussian: no row-to-row step within 0.3 mm of a jump exceeds a fifth of
    the jump, the median row-to-row change of the slope on the tread falls more than tenfold, and the
    rolling radius on the tread moves by less than 5e-6 m (measured 3.4e-6 m at 3.9 mm)."""
    from railmbs.contact import rsgeo_contact_table

    rs = read_rsgeo(DATA / "contact" / "rsgeo_s1002_uic60_1in40_dytsi.dat")
    ct = rsgeo_contact_table(rs, E=2.1e11, nu=0.27, r0=0.425)
    jumps = [j for j in ct.jumps() if j.side == "left"]
    assert [round(j.y * 1e3, 3) for j in jumps] == [7.365, 7.805]
    sm = ct.smoothed(1e-4)
    assert ct.smoothed(0.0) is ct and sm.description["smoothing_m"] == 1e-4
    assert sm.jumps() == []
    raw_step, sm_step = np.abs(np.diff(ct["left_delta"])), np.abs(np.diff(sm["left_delta"]))
    mid = 0.5 * (ct.y[1:] + ct.y[:-1])
    for j in jumps:
        near = np.abs(mid - j.y) < 0.3e-3
        assert raw_step[near].max() > 0.02
        assert sm_step[near].max() < 0.2 * raw_step[near].max()
    tread = (ct.y > 0) & (ct.y < 7e-3)
    rough = [np.median(np.abs(np.diff(t["left_delta"], 2))[tread[1:-1]]) for t in (ct, sm)]
    assert rough[1] < 0.1 * rough[0]
    assert np.abs(sm["left_r"] - ct["left_r"])[np.abs(ct.y) < 6e-3].max() < 5e-6
    assert ct.roughness() > 0.05 and sm.roughness() < 0.02  # measured 0.076, 0.012 (ours: 0.0027)
    with pytest.raises(ValueError, match="width"):
        ct.smoothed(-1e-4)
    with pytest.raises(ValueError, match="in mm"):
        ct.smoothed(0.1)


def test_element_normal_force_at_the_rsgeo_penetration_is_the_tabulated_force(cooperrider):
    """The RSGEO file is tabulated at a static wheel load: at each row the wheel's Hertz law in the
    wheel-rail element (its prepared columns: the ellipse coefficient and the curvature sum) must
    give the tabulated normal force at the tabulated penetration. Found: the file's penetration
    column is the *vertical* approach of the *other* wheel (the row at -y), so the normal approach of
    the wheel at row y is penetration(-y) cos(contact angle(y)). Read that way the force is
    reproduced to 1e-3 on 3362 of the 3401 rows, tread and flange (the RMS error is 3.7 %); the 39 others lie
    at the contact jumps (7.21-7.36, 7.65-7.80, 8.86 mm and one row at 1.73 mm), up to 65 %, where
    the column lags the jump. Read at the same row, as the layout suggests, the error is 27 %
    (median) and 400 % in the flange."""
    from railmbs.contact.hertz import effective_modulus
    from railmbs.engine import assemble

    m = assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G), 50.0)
    el = m.elements["truck leading wheelset"]
    t = el.contact.table
    rows = el.table_data
    ix = el.table_index
    es = effective_modulus(el.contact.E, el.contact.nu)
    N_tab = t["left_normal_force_rsgeo"]
    delta = rows[:, ix["left0_delta"]]

    def element_force(approach):
        scale = rows[:, ix["left0_hz_pen"]] * rows[:, ix["left0_AB"]] ** (1 / 3)
        return es * (np.maximum(approach, 0) / scale) ** 1.5

    other = element_force(t["right_penetration_rsgeo"] * np.cos(delta))  # the row at -y, made normal
    same = element_force(t["left_penetration_rsgeo"])
    err_other, err_same = np.abs(other / N_tab - 1), np.abs(same / N_tab - 1)
    flange = np.abs(t.y) > 8.5e-3
    print(f"rows within 1e-3: {(err_other < 1e-3).sum()} of {t.y.size}; rms {np.sqrt(np.mean(err_other**2)):.3f}; "
          f"same-row reading: median {np.median(err_same):.3f}, flange max {err_same[flange].max():.2f}")
    assert (err_other < 1e-3).mean() > 0.985
    assert (err_other[flange] < 1e-3).mean() > 0.99  # the flange rows too
    assert np.median(err_same) > 0.1  # the same-row reading is not the file's convention


def test_dytsi_reading_of_the_rsgeo_penetration_column(cooperrider):
    """``penetration="column"`` (DYTSI's normal law, sheet §3.3): the element's wheel takes the
    tabulated normal force at the same row's penetration column, on every row; the contact is then
    softer than Hertz's at the flange root (the scale is the ratio of the two approaches)."""
    from railmbs.contact.hertz import effective_modulus
    from railmbs.engine import assemble

    m = assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G, penetration="column"), 50.0)
    el = m.elements["truck leading wheelset"]
    t = el.contact.table
    rows, ix = el.table_data, el.table_index
    es = effective_modulus(el.contact.E, el.contact.nu)
    for side in ("left", "right"):
        scale = rows[:, ix[f"{side}0_hz_pen"]] * rows[:, ix[f"{side}0_AB"]] ** (1 / 3)
        force = es * (t[f"{side}_penetration_rsgeo"] / scale) ** 1.5
        assert np.allclose(force, t[f"{side}_normal_force_rsgeo"], rtol=1e-9)
    s = t["left_approach_scale"]
    root = (t.y > 8.5e-3) & (t.y < 9.5e-3)
    print(f"approach scale: tread {s[np.abs(t.y) < 8.5e-3].min():.2f}-{s[np.abs(t.y) < 8.5e-3].max():.2f}, "
          f"flange root median {np.median(s[root]):.2f}")
    assert np.median(s[root]) > 1.8
    assert s[t.y.size // 2] == pytest.approx(1.0, abs=1e-3)  # centred: both readings agree
    with pytest.raises(ValueError, match="penetration"):
        cooperrider.truck(table="rsgeo", penetration="file", G=cooperrider.G_PHYSICAL)
    with pytest.raises(ValueError, match="table='rsgeo'"):
        cooperrider.truck(table="railmbs", G=cooperrider.G_PHYSICAL, penetration="column")


def test_smoothing_keeps_the_rows_without_a_second_point(cooperrider):
    """Our table has a second contact point on some rows only (NaN elsewhere): smoothing keeps that
    pattern and smooths the second point's columns over the rows that have one (a plain Gaussian
    would spread the NaN over 5 widths and lose the second point near every row without one)."""
    t = cooperrider.contact_table(1e-5)
    s = t.smoothed(1e-4)
    for col in ("left_gap2", "left_delta2", "right_wheel_y2"):
        assert np.array_equal(np.isnan(s[col]), np.isnan(t[col]))
    have = np.isfinite(t["left_delta2"])
    assert have.sum() > 100
    assert np.abs(s["left_delta2"][have] - t["left_delta2"][have]).max() > 0  # smoothed ...
    assert np.nanmax(np.abs(s["left_delta2"] - t["left_delta2"])) < 0.5  # ... not replaced (rad)
    from scipy.ndimage import gaussian_filter1d

    plain = gaussian_filter1d(t["left_delta"], 10.0, mode="nearest", truncate=5.0)  # 0.1 mm / 0.01 mm rows
    assert np.allclose(s["left_delta"], plain, rtol=0, atol=1e-12)  # columns without gaps as before


def test_contact_tables_example_writes_its_comparison(tmp_path):
    import importlib.util

    path = Path(__file__).parents[1] / "examples" / "contact_tables.py"
    spec = importlib.util.spec_from_file_location("contact_tables_example", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    df = mod.main(out=tmp_path, dy=2e-5, linear=False)
    assert len(df) == 3 and (tmp_path / "contact_tables.png").stat().st_size > 1000
    curves = pd.read_csv(tmp_path / "contact_tables.csv")
    assert curves.shape == (1001, 7) and curves["y_m"].iloc[-1] == pytest.approx(0.01)
    assert df["conicity_at_1mm"].iloc[0] > 10 * df["conicity_at_1mm"].iloc[2]
