"""`ridegen simulate` end to end (a process writing its CSV) against the NumPy/SciPy peer's
compute time (simulate_numpy.py), in one run on one machine: the figure the issue "Fast end to
end" targets (ratio <= 2).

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
    ours, peer = [], []
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "sim.csv")
        cmd = [RIDEGEN, "simulate", MODEL, "--road", "iso8608:B", "--speed", "50", "--duration",
               "60", "--rate", "1000", "--seed", "1", "--out", out, "--format", "json"]
        for _ in range(a.repeat):
            t = time.perf_counter()
            r = subprocess.run(cmd, check=True, capture_output=True, text=True)
            ours.append(time.perf_counter() - t)
            p = subprocess.run([sys.executable, PEER, RIDEGEN, MODEL, "50", "60", "1000", "10"],
                               check=True, capture_output=True, text=True)
            peer_result = json.loads(p.stdout)
            peer.append(peer_result["compute_s"])
        size = os.path.getsize(out)
    sim = json.loads(r.stdout)
    o, q = statistics.median(ours), statistics.median(peer)
    print(f"ridegen simulate, end to end (process, {size / 1e6:.1f} MB CSV): median {o * 1e3:.0f} ms "
          f"of {a.repeat} ({', '.join(f'{x * 1e3:.0f}' for x in ours)})")
    print(f"NumPy/SciPy peer, compute only:                 median {q * 1e3:.0f} ms "
          f"({', '.join(f'{x * 1e3:.0f}' for x in peer)})")
    print(f"ratio ridegen / peer: {o / q:.2f}")
    print(f"\n{'output':26} {'ridegen rms':>12} {'peer rms':>12}")
    for name, m in sim["outputs"].items():
        print(f"{name:26} {m['rms']:12.4e} {peer_result['rms'][name]:12.4e}")


if __name__ == "__main__":
    main()
