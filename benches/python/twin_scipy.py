"""The twin's healthy machine in Python with scipy's LSODA: a same-machine peer for
`cargo bench --bench twin` (simulate_1s/healthy).

Same model as motordiag-twin (stationary alpha-beta frame, states i_sa, i_sb, i_ra, i_rb,
w_m; the paper's 500 W motor, 80 V peak at 50 Hz, fan load T = w_m / 400), 1 s recorded at
10 kHz from (approximately) the steady state, LSODA with rtol 1e-6 / atol 1e-9.

    python3 -m venv /tmp/scipy && /tmp/scipy/bin/pip install scipy
    /tmp/scipy/bin/python benches/python/twin_scipy.py
"""

import time

import numpy as np
from scipy.integrate import solve_ivp

RS, RR, LLS, LLR, LM, P, J = 2.3, 3.1, 5e-3, 1e-3, 90e-3, 1, 0.005
LS, LR = LLS + LM, LLR + LM
V, F = 80.0, 50.0
W = 2 * np.pi * F
L = np.array([[LS, 0, LM, 0], [0, LS, 0, LM], [LM, 0, LR, 0], [0, LM, 0, LR]])
LINV = np.linalg.inv(L)


def rhs(t, y):
    isa, isb, ira, irb, wm = y
    wr = P * wm
    va, vb = V * np.cos(W * t), V * np.sin(W * t)
    psa, psb = LR * ira + LM * isa, LR * irb + LM * isb
    b = np.array([va - RS * isa, vb - RS * isb, -RR * ira - wr * psb, -RR * irb + wr * psa])
    di = LINV @ b
    te = 1.5 * P * LM * (isb * ira - isa * irb)
    return [di[0], di[1], di[2], di[3], (te - wm / 400.0) / J]


def run():
    # Settle once (not timed), then time one recorded second from that state.
    y0 = solve_ivp(rhs, (0, 3), [0, 0, 0, 0, 0], method="LSODA", rtol=1e-6, atol=1e-9).y[:, -1]
    t_eval = np.arange(10_000) / 10_000.0
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        sol = solve_ivp(rhs, (0, 1), y0, method="LSODA", t_eval=t_eval, rtol=1e-6, atol=1e-9)
        best = min(best, time.perf_counter() - t0)
    peak = np.abs(sol.y[0]).max()
    print(f"scipy LSODA: 1 simulated second in {best * 1e3:.1f} ms (best of 5); "
          f"peak i_a {peak:.3f} A, speed {sol.y[4, -1]:.2f} rad/s")


if __name__ == "__main__":
    run()
