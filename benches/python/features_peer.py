"""One feature window in numpy: a same-machine peer for `cargo bench --bench features`
(window_1s_10khz_park_fast_f_ami101_summary) and the `profile` example of motordiag-features.

The same window as the Rust bench, sample for sample (splitmix64 uniforms through
Box-Muller, seed 42): 1 s at 10 kHz, 1 A positive sequence at 43.21 Hz, 3 % negative
sequence, 0.5 % white noise. The same computation, written independently in numpy:
- Park modulus sqrt(I_d^2 + I_q^2) (eq. 1-3);
- f by the largest bin in 20..60 Hz of |P(f)|^2 + |P(-f)|^2, P the FFT of the centred
  phases' Park vector (plus 2|Z|^2 of their zero sequence when it holds over 1 % of the
  energy), Candan's bias-corrected interpolator on those peaks, then Newton steps (central differences) on the exact
  least-squares cost J(w) = mean over phases of the energy projected on {1, cos wn, sin wn};
- AMI of the modulus over the 101 lags round(Fs/(2f)) +- 50, 16 equal bins over the
  window's min..max, each lag's joint histogram with the pairs' own marginals, in nats;
- the summary: modulus mean/std/min/max, the 2f component of the modulus fitted by least
  squares, the per-phase RMS imbalance.
It prints ms per window (best of many) and f, AMI at the ripple period, to set beside the
Rust figures of the same run:

    python3 -m venv /tmp/np && /tmp/np/bin/pip install numpy
    /tmp/np/bin/python benches/python/features_peer.py
    RAYON_NUM_THREADS=1 cargo run --release -p motordiag-features --example profile
"""

import time

import numpy as np

FS, N, F = 10_000.0, 10_000, 43.21
BINS, HALF = 16, 50
F_MIN, F_MAX = 20.0, 60.0
MASK = (1 << 64) - 1


def gaussians(seed, count):
    """The bench's Noise: splitmix64 uniforms u, v -> sqrt(-2 ln u) cos(2 pi v)."""
    k = np.arange(1, 2 * count + 1, dtype=np.uint64)
    with np.errstate(over="ignore"):
        z = np.uint64(seed) + k * np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        z = z ^ (z >> np.uint64(31))
    u = ((z >> np.uint64(11)).astype(np.float64) + 0.5) / float(1 << 53)
    return np.sqrt(-2.0 * np.log(u[0::2])) * np.cos(2.0 * np.pi * u[1::2])


def window():
    g = gaussians(42, 3 * N).reshape(3, N)
    th = 2.0 * np.pi * F * np.arange(N) / FS
    return np.stack([
        np.cos(th - k * 2 * np.pi / 3) + 0.03 * np.cos(th + k * 2 * np.pi / 3 + 0.4) + 0.005 * g[k]
        for k in range(3)
    ])


def park_modulus(x):
    d = np.sqrt(2.0 / 3.0) * x[0] - (x[1] + x[2]) / np.sqrt(6.0)
    q = (x[1] - x[2]) / np.sqrt(2.0)
    return np.sqrt(d * d + q * q)


def cost(xc, w, n_idx):
    """J(w) for centred phases xc (3 x N): mean projected energy on {1, cos wn, sin wn}."""
    c, s = np.cos(w * n_idx), np.sin(w * n_idx)
    basis = np.stack([np.ones_like(c), c, s])
    gram = basis @ basis.T
    rhs = xc @ basis.T  # 3 phases x 3 parameters
    theta = np.linalg.solve(gram, rhs.T)
    return float(np.sum(rhs.T * theta)) / 3.0


def supply(x):
    n_idx = np.arange(N, dtype=np.float64)
    xc = x - x.mean(axis=1, keepdims=True)
    d = np.sqrt(2.0 / 3.0) * xc[0] - (xc[1] + xc[2]) / np.sqrt(6.0)
    q = (xc[1] - xc[2]) / np.sqrt(2.0)
    p = np.fft.fft(d + 1j * q)
    zs = xc.sum(axis=0) / np.sqrt(3.0)
    e_zero = float(zs @ zs)
    z = np.fft.fft(zs) if e_zero > 1e-2 * float(d @ d + q @ q) else None
    binw = 2 * np.pi / N
    w_lo, w_hi = 2 * np.pi * F_MIN / FS, 2 * np.pi * F_MAX / FS
    k_lo, k_hi = max(int(np.floor(w_lo / binw)), 1), min(int(np.ceil(w_hi / binw)), N // 2 - 1)
    ks = np.arange(k_lo, k_hi + 1)
    power = np.abs(p[ks]) ** 2 + np.abs(p[N - ks]) ** 2
    if z is not None:
        power += 2 * np.abs(z[ks]) ** 2
    k = k_lo + int(np.argmax(power))
    # The peak at +f, the one at -f with its bins mirrored, the zero sequence's.
    peaks = [(p[k - 1], p[k], p[k + 1], 1.0), (p[(N - k + 1) % N], p[N - k], p[N - k - 1], 1.0)]
    if z is not None:
        peaks.append((z[k - 1], z[k], z[k + 1], 2.0))
    xm, x0, xp, share = (np.array(v) for v in zip(*peaks))
    corr = np.tan(np.pi / N) / (np.pi / N)
    delta = np.clip(corr * np.real((xm - xp) / (2 * x0 - xm - xp)), -1, 1)
    wgt = share * np.abs(x0) ** 2
    w = float(np.clip((k + np.sum(wgt * delta) / np.sum(wgt)) * binw, w_lo, w_hi))
    h = 1e-3 * binw
    for _ in range(12):
        jm, j0, jp = cost(xc, w - h, n_idx), cost(xc, w, n_idx), cost(xc, w + h, n_idx)
        d1, d2 = (jp - jm) / (2 * h), (jp - 2 * j0 + jm) / (h * h)
        step = np.clip(-d1 / d2, -0.5 * binw, 0.5 * binw) if d2 < 0 else 0.25 * binw * np.sign(d1)
        nxt = float(np.clip(w + step, w_lo, w_hi))
        moved, w = abs(nxt - w), nxt
        if moved < 1e-4 * binw:
            break
        h = min(max(moved, 1e-4 * binw), 1e-3 * binw)
    return w * FS / (2 * np.pi)


def xlnx(c):
    c = c[c > 0].astype(np.float64)
    return float(np.sum(c * np.log(c)))


def ami(m, lags):
    lo, hi = m.min(), m.max()
    idx = np.clip(((m - lo) * (BINS / (hi - lo))).astype(np.int64), 0, BINS - 1)
    out = []
    for lag in lags:
        a, b = idx[: N - lag], idx[lag:]
        joint = np.bincount(a * BINS + b, minlength=BINS * BINS)
        mm = N - lag
        val = np.log(mm) + (xlnx(joint) - xlnx(np.bincount(a, minlength=BINS))
                            - xlnx(np.bincount(b, minlength=BINS))) / mm
        out.append(max(val, 0.0))
    return np.array(out)


def tone(m, f):
    n_idx = np.arange(N)
    w = 2 * np.pi * f / FS
    basis = np.stack([np.ones(N), np.cos(w * n_idx), np.sin(w * n_idx)]).T
    theta, *_ = np.linalg.lstsq(basis, m, rcond=None)
    return float(np.hypot(theta[1], theta[2]))


def features(x):
    f = supply(x)
    m = park_modulus(x)
    stats = (m.mean(), m.std(), m.min(), m.max())
    c = int(round(FS / (2 * f)))
    values = ami(m, range(c - HALF, c + HALF + 1))
    twice = tone(m, 2 * f)
    rms = np.sqrt(np.mean((x - x.mean(axis=1, keepdims=True)) ** 2, axis=1))
    imbalance = float(np.max(np.abs(rms - rms.mean())) / rms.mean())
    return f, stats, values, twice, imbalance


def main():
    x = window()
    best = float("inf")
    for _ in range(30):
        t0 = time.perf_counter()
        for _ in range(5):
            out = features(x)
        best = min(best, (time.perf_counter() - t0) / 5)
    f, stats, values, twice, imbalance = out
    print(f"numpy peer: {best * 1e3:.3f} ms/window (best of 30 batches of 5); "
          f"f = {f:.6f} Hz, AMI at lag {int(round(FS / (2 * f)))} = {values[HALF]:.6f} nats, "
          f"2f amplitude {twice:.5f}, ripple pp/mean {(stats[3] - stats[2]) / stats[0]:.5f}, "
          f"RMS imbalance {imbalance:.5f}")


if __name__ == "__main__":
    main()
