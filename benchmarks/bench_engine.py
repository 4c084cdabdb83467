"""Engine benchmarks (run on demand: ``python benchmarks/bench_engine.py``).

1. The Cooperrider-type bogie with conical wheels and linear creep (the equations of
   :mod:`railmbs.reference`) at 70 m/s, rtol 1e-6: Exudyn (DOPRI5, Python connector user functions)
   against scipy ``solve_ivp`` (RK45) on the numpy reference model, the same equations and
   tolerance, measured in the same run; simulated seconds per wall second and their ratio.
2. The nonlinear lateral/yaw Cooperrider truck (``vehicles/cooperrider.py:lateral_truck``: S1002/UIC60,
   SHE, quasi-static contact) hunting on its 1 mm limit cycle at 70 m/s, rtol 1e-6: Exudyn (DOPRI5,
   compiled wheel-rail kernel) against scipy ``solve_ivp`` (RK45) on the same equations in numpy
   (:func:`railmbs.reference.bogie_rhs` with the Python wheel-rail reference forces); ratio.
3. The full nonlinear Cooperrider truck (S1002/UIC60, SHE) hunting at 70 m/s, rtol 1e-6, elastic and
   quasi-static (kinematic) normal contact: simulated seconds per wall second, and where the time
   goes (user-function calls x cost per call).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from railmbs import reference as ref
from railmbs.engine import assemble, simulate
from railmbs.vehicle import BogieFrame, ConicalContact, LinearCreep, SpringDamper, Wheelset, two_axle_bogie
from railmbs.vehicle.loader import load_script

V = 70.0
T_END = 3.0


def _cooperrider():
    return load_script(Path(__file__).parents[1] / "vehicles" / "cooperrider.py")


def linear_bogie():
    w = ref.ConicalWheelsetData(1022, 678, 1.2e7, 1.1e7, 0.7163, 0.4572, 0.15)
    d = ref.BogieData(w, 1.074, 2918.9, 6780, ky1=2 * 1.823e6, kpsi1=2 * 3.646e6 * 0.62**2, ky2=364600,
                      kpsi2=4.065e6, cy2=58400, cpsi2=750010)
    ws = Wheelset("ws", w.m, (678, 80, w.I), (0, 0, w.r0), free=("y", "yaw"), r0=w.r0)
    fr = BogieFrame("frame", d.mf, (6780, 6780, d.If), (0, 0, 0.5012), free=("y", "yaw"))
    sec = (SpringDamper("secondary", "ground", "frame", (0, 0, 0.5012), stiffness=(0, d.ky2, 0),
                        damping=(0, d.cy2, 0), rot_stiffness=(0, 0, d.kpsi2), rot_damping=(0, 0, d.cpsi2)),)
    veh = two_axle_bogie(ws, fr, d.b, ConicalContact(w.conicity, w.l0), LinearCreep(w.f11, w.f22),
                         primary_half_spacing=0.62, primary_stiffness=(3.646e6, 1.823e6, 0.0), secondary=sec)
    return d, assemble(veh, V)


def count_calls(model):
    """A function giving the wheel-rail user-function calls by Exudyn since this call."""
    elements = list(model.elements.values())
    start = sum(el.calls for el in elements)
    return lambda: sum(el.calls for el in elements) - start


def per_call(fn, n: int = 5000) -> float:
    """Wall time of one call of ``fn`` (s), after a warm-up call (compilation, caches)."""
    fn()
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def main() -> None:
    d, m = linear_bogie()
    simulate(m, 0.01, m.disturbed_state(**{"frame wheelset 1__y": 1e-3}), speed=V)  # load the compiled kernel
    A = ref.first_order(*ref.bogie_matrices(d, V))
    growth = np.linalg.eigvals(A).real.max()
    x0 = m.disturbed_state(**{"frame wheelset 1__y": 1e-3})
    t0 = time.perf_counter()
    tr = simulate(m, T_END, x0, speed=V, rtol=1e-6, atol=1e-9)
    t_exu = time.perf_counter() - t0
    z0 = np.zeros(12)
    z0[0] = 1e-3
    t0 = time.perf_counter()
    sol = solve_ivp(lambda t, z: A @ z, (0, T_END), z0, rtol=1e-6, atol=1e-9, method="RK45")
    t_sp = time.perf_counter() - t0
    print(f"linear Cooperrider-type bogie at {V} m/s (largest real part {growth:+.2f} 1/s), {T_END} s, rtol 1e-6:")
    print(f"  Exudyn DOPRI5: {T_END / t_exu:8.1f} sim-s/wall-s ({tr.status})")
    print(f"  scipy RK45 on the numpy reference: {T_END / t_sp:8.1f} sim-s/wall-s ({sol.nfev} RHS evaluations)")
    print(f"  ratio Exudyn / scipy: {t_sp / t_exu:.2f}")
    t0 = time.perf_counter()
    tri = simulate(m, T_END, x0, speed=V, solver="implicit", max_step=1e-3, rtol=1e-8, atol=1e-12)
    t_imp = time.perf_counter() - t0
    sol_ref = solve_ivp(lambda t, z: A @ z, (0, T_END), z0, t_eval=tri.t, rtol=1e-11, atol=1e-15)
    err = np.max(np.abs(sol_ref.y[0] - tri["frame wheelset 1.y"])) / 1e-3
    print(f"  Exudyn implicit, h = 1 ms: {T_END / t_imp:8.1f} sim-s/wall-s (max error {err:.1e} of the disturbance); "
          f"ratio to scipy {t_sp / t_imp:.2f}")

    cr = _cooperrider()
    ml = assemble(cr.lateral_truck(), V)
    els = [ml.elements["frame wheelset 1"], ml.elements["frame wheelset 2"]]

    def contact(i, y, psi, yd, psid):
        F, M = els[i].evaluate(0.0, (0.0, y, 0.0), (0.0, 0.0, psi), (0.0, yd, 0.0), (0.0, 0.0, psid), record=False)
        return F[1], M[2]

    f = ref.bogie_rhs(cr.lateral_truck_data(), V, contact)
    xl = ml.disturbed_state(**{"frame wheelset 1__y": 3e-3})
    zl = np.zeros(12)
    zl[0] = 3e-3
    calls = count_calls(ml)
    t0 = time.perf_counter()
    trl = simulate(ml, T_END, xl, speed=V, rtol=1e-6, atol=1e-9, output_step=0.01)
    t_exu = time.perf_counter() - t0
    t0 = time.perf_counter()
    sol = solve_ivp(f, (0, T_END), zl, rtol=1e-6, atol=1e-9, method="RK45")
    t_sp = time.perf_counter() - t0
    amp = 0.5 * np.ptp(trl["frame wheelset 1.y"][trl.t >= T_END - 1.0])
    print(f"lateral Cooperrider truck (S1002/UIC60, SHE, quasi-static) hunting at {V} m/s ({amp * 1e3:.2f} mm), "
          f"{T_END} s, rtol 1e-6:")
    print(f"  Exudyn DOPRI5: {T_END / t_exu:8.2f} sim-s/wall-s ({trl.status}, {calls()} wheel-rail calls)")
    print(f"  scipy RK45 on the numpy reference: {T_END / t_sp:8.2f} sim-s/wall-s ({sol.nfev} RHS evaluations)")
    print(f"  ratio Exudyn / scipy: {t_sp / t_exu:.2f}")
    for normal in ("elastic", "kinematic"):
        mt = assemble(cr.truck(table="railmbs", G=cr.G_PHYSICAL, table_dy=2e-5, normal=normal), V)
        calls = count_calls(mt)
        x0 = mt.disturbed_state(**{"truck leading wheelset__y": 1e-3})
        t0 = time.perf_counter()
        trt = simulate(mt, 1.0, x0, speed=V, rtol=1e-6, atol=1e-8, output_step=0.01)
        wall = time.perf_counter() - t0
        n_calls = calls()
        # cost of one wheel-rail call, measured on its own: the user function Exudyn calls (compiled
        # kernel inside), and the Python reference implementation of the same forces
        el = next(iter(mt.elements.values()))
        i = mt.index(f"{el.wheelset.name}.x")
        q = mt.state_vector()
        n = mt.n_coordinates
        qo = np.concatenate([q[i:i + 6], [q[el.spin_index]]])
        vo = np.concatenate([[0.0, 0.01, 0.0, 0.01, 0.0, 0.01], [0.0]])
        t_uf = per_call(lambda e=el, a=qo, b=vo: e.generic_user_function(None, 0.0, 0, a, b))
        state = el.wheelset_state(q[:n], q[n:], i)
        t_py = per_call(lambda e=el, s=state: e.evaluate(0.0, *s, record=False), 2000)
        print(f"Cooperrider truck ({normal} normal contact, SHE) at {V} m/s, 1 s, rtol 1e-6: "
              f"{1.0 / wall:.2f} sim-s/wall-s; {n_calls} wheel-rail calls x {t_uf * 1e6:.1f} us = "
              f"{n_calls * t_uf:.2f} s of {wall:.2f} s wall ({n_calls * t_uf / wall:.0%} in user functions, "
              f"the rest in Exudyn); evaluate() (the same kernel with per-point details) costs "
              f"{t_py * 1e6:.1f} us per call "
              f"({n_calls * t_py:.2f} s)")
        y_ref = trt["truck leading wheelset.y"]
        for h in (2.5e-4, 5e-4):
            c0 = calls()
            t0 = time.perf_counter()
            tri = simulate(mt, 1.0, x0, speed=V, solver="implicit", max_step=h, output_step=0.01)
            w_i = time.perf_counter() - t0
            y = tri["truck leading wheelset.y"]
            env = 0.5 * np.ptp(y[tri.t >= 0.5]) / (0.5 * np.ptp(y_ref[trt.t >= 0.5])) - 1
            print(f"  implicit h = {h * 1e3:g} ms: {1.0 / w_i:.2f} sim-s/wall-s ({wall / w_i:.1f}x DOPRI5), "
                  f"{calls() - c0} wheel-rail calls, envelope over 0.5-1 s {env:+.2%} of DOPRI5")


if __name__ == "__main__":
    main()
