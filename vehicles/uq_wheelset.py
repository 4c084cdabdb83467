"""The dry-friction wheelset of the UQ studies (../shared/references/uq_wheelset.md): a reduced
lateral/yaw model, not a multibody vehicle, so it has no ``VEHICLES`` entry for ``railmbs
critical``; use it from Python (:mod:`railmbs.friction_wheelset`).

The source gives no parameter values. Provenance of the defaults:

| parameter | value | unit | source |
|---|---|---|---|
| m | 1022 | kg | Cooperrider wheelset mass (../shared/vehicles/cooperrider.md §1) |
| I | 678 | kg m^2 | Cooperrider wheelset yaw inertia (§1) |
| l0 | 0.7163 | m | half contact distance, closed-form case B (../shared/references/closed_forms.md) |
| r0 | 0.4572 | m | case B |
| conicity | 0.05 | - | case B |
| Ks | 1.823e6 | N/m | each of the two lateral springs: the Cooperrider primary lateral stiffness K1 (§0) |
| C | 1.2105e7 | N | case B's f11, so that f11 = C / psi_x |
| psi_x, psi_y | 1, 1.1113 | - | f11 / f22 of case B (1.2105e7 / 1.0893e7) |
| mu_t | 9990 | N | 0.15 x the Cooperrider wheel load 66 602 N (sheet §2.3, mu §3.5) |
| N | 10 000 | N | *estimate*: friction force mu_s N = 2 kN, the spring force at 0.55 mm |
| mu_s, mu_d | 0.2, 0.15 | - | *estimates*: steel on steel friction wedges, dynamic below static |
| alpha | 1000 | s/m | *estimate*: the switch is within 1 mm/s of zero velocity |
| a, l | 0, 20 | m | *estimate*: perfect track by default; l near the hunting wavelength (Klingel 16.1 m) |
"""

from __future__ import annotations

from railmbs.friction_wheelset import FrictionWheelset


def wheelset(**params) -> FrictionWheelset:
    """The UQ wheelset with the defaults of the module's table; any field of
    :class:`~railmbs.friction_wheelset.FrictionWheelset` (SI units) may be given."""
    return FrictionWheelset(**params)
