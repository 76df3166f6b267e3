"""The NumPy/SciPy peer of `ridegen simulate`, for the end-to-end comparison in
benches/simulate_vs_numpy.sh (issue "Fast end to end").

What a ride engineer would write without ridegen, given the model's matrices (here read from
`ridegen matrices --format json`, which also gives the output rows and the contacts' offsets):

- road: an ISO 8608 spectrum Gd(n) = Gd(n0) (n/n0)^-w on [n_min, n_max], synthesised by one
  inverse real FFT per contact on the sampling grid (random phases, delay as a phase shift),
  and its slope by the FFT of i 2 pi n Z;
- response: the first-order state-space form x' = A x + B u, x = [q, q'], u = [r, r'],
  diagonalised (A = V diag(l) V^-1) and each mode filtered exactly for input that is linear
  between samples (first-order hold) with scipy.signal.lfilter;
- outputs: y = Oq q + Ov q' + Oa q'' + Or r + Orv r', q'' from the equations of motion.

It prints its compute time (interpreter start-up and reading the JSON excluded) and the
unweighted r.m.s. of every output as JSON on stdout. Weighting filters are not applied (the
peer's figure is for the road and the stepping, as the issue measured it).
"""
import json
import subprocess
import sys
import time

import numpy as np
from scipy.signal import lfilter


def main():
    ridegen, model = sys.argv[1], sys.argv[2]
    speed = float(sys.argv[3]) / 3.6
    duration, rate, lead_in = float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
    gd0, w, n0, n_min, n_max = 64e-6, 2.0, 0.1, 0.011, 2.83  # ISO 8608 class B
    m = json.loads(subprocess.run([ridegen, "matrices", model, "--format", "json"],
                                  check=True, capture_output=True, text=True).stdout)
    t0 = time.perf_counter()
    M, C, K = (np.array(m[k]) for k in ("M", "C", "K"))
    Kq, Cq = np.array(m["Kq"]), np.array(m["Cq"])
    offsets = np.array(m["input_offsets_m"])
    n, r = M.shape[0], Kq.shape[1]
    h = 1.0 / rate
    total = int(round((lead_in + duration) * rate))
    lead = int(round(lead_in * rate))
    dx = speed * h
    # Road: one rfft grid long enough for the record and the wheelbase, no repeat.
    nfft = int(2 ** np.ceil(np.log2(1.05 * (total + offsets.max() / dx))))
    dn = 1.0 / (nfft * dx)
    freq = np.arange(nfft // 2 + 1) * dn
    band = (freq >= n_min) & (freq <= n_max)
    amp = np.zeros_like(freq)
    amp[band] = np.sqrt(2.0 * gd0 * (freq[band] / n0) ** -w * dn)
    rng = np.random.default_rng(1)
    spectrum = amp * np.exp(1j * rng.uniform(0, 2 * np.pi, freq.size)) * nfft / 2
    shift = np.exp(-2j * np.pi * np.outer(offsets, freq))  # contact j at x - d_j
    z = np.fft.irfft(spectrum * shift, nfft, axis=1)[:, :total]
    slope = np.fft.irfft(spectrum * shift * (2j * np.pi * freq), nfft, axis=1)[:, :total]
    u = np.vstack([z, speed * slope])  # (2r, total)
    # State space and its modes.
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((n, 2 * r)), Minv @ np.hstack([Kq, Cq])])
    lam, V = np.linalg.eig(A)
    Bm = np.linalg.solve(V, B) @ u  # modal inputs, (2n, total)
    # Exact first-order hold per mode: z' = l z + b(t), b linear over each step.
    e = np.exp(lam * h)
    g1 = (e - 1) / lam  # integral of e^{l s}
    g2 = (e - 1 - lam * h) / (lam ** 2 * h)  # integral of e^{l s} s/h, reversed below
    c_new = g2  # weight of b[k+1]
    c_old = g1 - g2  # weight of b[k]
    x = np.empty((2 * n, total), dtype=complex)
    for k in range(2 * n):
        # z[k+1] = e z[k] + c_old b[k] + c_new b[k+1]
        b = Bm[k]
        x[k] = lfilter([c_new[k], c_old[k]], [1.0, -e[k]], b)
    x = np.ascontiguousarray((V @ x).real)
    q, v = x[:n], x[n:]
    acc = Minv @ (np.hstack([Kq, Cq]) @ u - C @ v - K @ q)
    # Every output at once: y = O [q; q'; q''] + E [r; r'].
    O = np.array([o["displacement"] + o["velocity"] + o["acceleration"] for o in m["outputs"]])
    E = np.array([o["road"] + o["road_rate"] for o in m["outputs"]])
    y = O @ np.vstack([q, v, acc]) + E @ u
    rms = {o["name"]: float(np.sqrt(np.mean(y[i, lead:] ** 2))) for i, o in enumerate(m["outputs"])}
    elapsed = time.perf_counter() - t0
    print(json.dumps({"compute_s": elapsed, "rms": rms}))


if __name__ == "__main__":
    main()
