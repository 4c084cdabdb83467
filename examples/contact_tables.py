"""Our S1002/UIC60 1:40 contact table beside the RSGEO table of the published Cooperrider model.

Run: ``python examples/contact_tables.py`` (about 20 s). Prints, for each table, the rolling-radius
difference over 2y, the contact-angle difference and the EN 15302 equivalent conicity at a few
lateral displacements and amplitudes, the flange-contact onset and the truck's linear critical speed
on it; writes ``contact_tables.csv`` (the functions over y, SI units) and ``contact_tables.png`` into
``--out DIR`` (default ``contact_tables/``).

The tables: ours at the nominal gauge 1435 mm and flange-back spacing 1360 mm (``table="railmbs"``),
ours with the flange-back spacing 1355 mm (5 mm more flangeway clearance, which our profiles need to
behave like the RSGEO table), and the RSGEO file of the DYTSI code (the default of
``vehicles/cooperrider.py``). Results depend only on gauge minus flange-back spacing: moving both by
the same amount moves rails and wheels together.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from railmbs.vehicles import cooperrider as coop  # noqa: E402

from railmbs.contact.conicity import table_conicity  # noqa: E402
from railmbs.engine import assemble  # noqa: E402
from railmbs.stability import linear_critical_speed  # noqa: E402

Y_REPORT = (0.1e-3, 0.5e-3, 1e-3, 3e-3, 5e-3, 7e-3)  # m
AMPLITUDES = (1e-3, 2e-3, 3e-3, 4e-3, 6e-3)  # m


def tables(dy: float = 1e-5) -> dict:
    """The three tables by label: (table, the truck builder's parameters that put the truck on it).
    Ours are the builder's own (cached) tables, so the truck's linear speed reuses them."""
    out = {}
    for fb in (coop.FLANGE_BACK, 1.355):
        out[f"ours, gauge 1435 / flange back {fb * 1e3:.0f} mm"] = (
            coop.contact_table(dy, flange_back_spacing=fb),
            {"table": "railmbs", "table_dy": dy, "flange_back_spacing": fb})
    out["RSGEO (DYTSI, published model)"] = (coop.rsgeo_table(), {"table": "rsgeo"})
    return out


def summary(label: str, table, truck: dict | None = None) -> dict:
    """Functions of one table at the report points; with ``truck`` (builder parameters) also the
    truck's linear critical speed (m/s) and frequency (Hz) on it with the shear modulus and with the
    published model's G."""
    dr = table.delta_r()
    d_delta = table["left_delta"] - table["right_delta"]
    row = {"table": label, "flange_onset_mm": table.flange_contact_onset()["left"] * 1e3}
    for y in Y_REPORT:
        row[f"dr_over_2y_at_{y * 1e3:g}mm"] = float(np.interp(y, table.y, dr) / (2 * y))
        row[f"d_delta_at_{y * 1e3:g}mm"] = float(np.interp(y, table.y, d_delta))
    for a, lam in zip(AMPLITUDES, table_conicity(table, AMPLITUDES), strict=True):
        row[f"conicity_at_{a * 1e3:g}mm"] = float(lam)
    if truck is not None:
        for tag, G in (("shear_G", coop.G_PHYSICAL), ("published_G", coop.DYTSI_G)):
            lin = linear_critical_speed(assemble(coop.truck(G=G, **truck), 40.0), 20.0, 200.0)
            row[f"v_linear_{tag}_m_s"] = lin.v_linear
            row[f"f_linear_{tag}_hz"] = lin.hopf[0].frequency if lin.hopf else float("nan")
    return row


def main(out: Path = Path("."), dy: float = 1e-5, linear: bool = True) -> pd.DataFrame:
    tabs = tables(dy)
    rows = [summary(label, t, kw if linear else None) for label, (t, kw) in tabs.items()]
    df = pd.DataFrame(rows)
    with pd.option_context("display.width", 200, "display.max_columns", 50, "display.precision", 4):
        print(df.set_index("table").T)
    y = np.linspace(0.0, 10e-3, 1001)
    cols = {"y_m": y}
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for label, (t, _) in tabs.items():
        dr = np.interp(y, t.y, t.delta_r())
        dd = np.interp(y, t.y, t["left_delta"] - t["right_delta"])
        amps = np.linspace(0.5e-3, 8e-3, 31)
        lam = table_conicity(t, amps)
        cols[f"delta_r_m [{label}]"] = dr
        cols[f"delta_delta_rad [{label}]"] = dd
        axes[0].plot(y * 1e3, dr * 1e3, label=label)
        axes[1].plot(y * 1e3, dd, label=label)
        axes[2].plot(amps * 1e3, lam, label=label)
    pd.DataFrame(cols).to_csv(out / "contact_tables.csv", index=False)
    axes[0].set_ylabel("rolling-radius difference (mm)")
    axes[1].set_ylabel("contact-angle difference (rad)")
    axes[2].set_ylabel("equivalent conicity EN 15302 (-)")
    for ax in axes[:2]:
        ax.set_xlabel("lateral displacement y (mm)")
    axes[2].set_xlabel("amplitude (mm)")
    axes[0].set_yscale("symlog", linthresh=0.05)
    axes[1].set_yscale("symlog", linthresh=0.01)
    axes[2].legend(fontsize=7)
    fig.suptitle("S1002 / UIC60 1:40: our tables and the published model's RSGEO table", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "contact_tables.png", dpi=110)
    plt.close(fig)
    return df


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("contact_tables"), help="output folder (made if missing)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    main(out=args.out)
