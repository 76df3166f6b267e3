"""`ridegen simulate` end to end (a process writing its CSV, its `.npy`, or only the metrics)
against the NumPy/SciPy peer's compute time (simulate_numpy.py), in one run on one machine:
the figures the issue "Fast at every size" targets (CSV <= 1.2, binary <= 0.5 of the peer).

    python3 benches/peer/compare_simulate.py [--repeat 5]

Needs a release build (`cargo build --release`) and numpy and scipy (`pip install numpy scipy`).
Prints the median of each and their ratio, and the two runs' unweighted r.m.s. of every output
side by side: different realisations of the same road (own random phases), so they agree only
within the statistical spread of a 60 s record (a few per cent), which is a check that both
compute the same thing.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RIDEGEN = os.path.join(ROOT, "target", "release", "ridegen")
MODEL = os.path.join(ROOT, "models", "tractor_semitrailer.yaml")
PEER = os.path.join(ROOT, "benches", "peer", "simulate_numpy.py")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    if not os.path.exists(RIDEGEN):
        sys.exit("build first: cargo build --release")
    ours, binary, metrics_only, peer = [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        out, npy = os.path.join(tmp, "sim.csv"), os.path.join(tmp, "sim.npy")
        cmd = [RIDEGEN, "simulate", MODEL, "--road", "iso8608:B", "--speed", "50", "--duration",
               "60", "--rate", "1000", "--seed", "1", "--format", "json"]

        def timed(args, into):
            t = time.perf_counter()
            r = subprocess.run(cmd + args, check=True, capture_output=True, text=True)
            into.append(time.perf_counter() - t)
            return r

        for _ in range(a.repeat):
            r = timed(["--out", out], ours)
            timed(["--out", npy], binary)
            timed([], metrics_only)
            p = subprocess.run([sys.executable, PEER, RIDEGEN, MODEL, "50", "60", "1000", "10"],
                               check=True, capture_output=True, text=True)
            peer_result = json.loads(p.stdout)
            peer.append(peer_result["compute_s"])
        size, size_npy = os.path.getsize(out), os.path.getsize(npy)
    sim = json.loads(r.stdout)
    q = statistics.median(peer)

    def row(label, xs):
        m = statistics.median(xs)
        print(f"{label:48} median {m * 1e3:5.0f} ms ({', '.join(f'{x * 1e3:.0f}' for x in xs)}) "
              f"ratio to the peer {m / q:.2f}")

    print(f"one run, {a.repeat} repeats each, medians:")
    row(f"ridegen simulate, process, CSV ({size / 1e6:.1f} MB)", ours)
    row(f"ridegen simulate, process, .npy ({size_npy / 1e6:.1f} MB)", binary)
    row("ridegen simulate, process, metrics only", metrics_only)
    print(f"{'NumPy/SciPy peer, compute only':48} median {q * 1e3:5.0f} ms "
          f"({', '.join(f'{x * 1e3:.0f}' for x in peer)})")
    print(f"\n{'output':26} {'ridegen rms':>12} {'peer rms':>12}")
    for name, m in sim["outputs"].items():
        print(f"{name:26} {m['rms']:12.4e} {peer_result['rms'][name]:12.4e}")


if __name__ == "__main__":
    main()
