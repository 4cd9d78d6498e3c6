"""simulate_batch from Python against the engine's own figures (`bha-server bench sim`).

1. 1 000 catheter_2 fields through `bha.simulate_batch(threads=1)`, per simulation (wall and
   process CPU time), beside `bha-server bench sim --batch 4` on the same morphology (the batch
   engine on one thread, per simulation) when a bha-server binary is given (BHA_SERVER or
   --server).
2. The same 1 000 fields with threads=2: the speed-up over threads=1.
3. One `bha.simulate` call on a prepared morphology against the Rust run alone (`bench sim`'s
   run on a prepared world): the binding's overhead per call, in µs.

    python bench/bench_batch.py [--fields 1000] [--server PATH] [--morphology SPEC]

The machine's other load inflates wall times; the CPU times are the steadier figures.
"""

import argparse
import json
import os
import subprocess
import time
from pathlib import Path

import numpy as np

import bha

REPO = Path(__file__).resolve().parents[2]


def default_morphology() -> str:
    root = Path(os.environ.get("BHA_PAPER_DATA", REPO.parent / "shared"))
    path = root / "morphologies" / "catheter_2.json"
    return str(path) if path.exists() else "builtin:bender"


def timed(f, repeat=1):
    wall0, cpu0 = time.perf_counter(), time.process_time()
    for _ in range(repeat):
        f()
    return (time.perf_counter() - wall0) / repeat, (time.process_time() - cpu0) / repeat


def server_figures(server: str, spec: str, repeat: int) -> dict:
    run = subprocess.run(
        [server, "bench", "sim", "--morphology", spec, "--batch", "4", "--repeat", str(repeat),
         "--format", "json"],
        capture_output=True, text=True, check=True,
    )
    return json.loads(run.stdout)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fields", type=int, default=1000)
    parser.add_argument("--morphology", default=default_morphology())
    parser.add_argument("--server", default=os.environ.get("BHA_SERVER"))
    parser.add_argument("--calls", type=int, default=200)
    args = parser.parse_args()

    m = bha.load_morphology(args.morphology)
    rng = np.random.default_rng(0)
    fields = rng.uniform(0, 1, (args.fields, m.cell_count))
    bha.simulate_batch(m, fields[:8], threads=1)  # prepares the world, warms up
    print(f"{m.name}: {m.voxel_count} voxels, {args.fields} fields, {bha.batch_lanes()} lanes")

    w1, c1 = timed(lambda: bha.simulate_batch(m, fields, threads=1))
    print(f"simulate_batch threads=1: {w1 * 1e3 / args.fields:.4f} ms/sim wall, "
          f"{c1 * 1e3 / args.fields:.4f} ms/sim CPU")
    w2, c2 = timed(lambda: bha.simulate_batch(m, fields, threads=2))
    print(f"simulate_batch threads=2: {w2 * 1e3 / args.fields:.4f} ms/sim wall "
          f"(speed-up {w1 / w2:.2f}x), {c2 * 1e3 / args.fields:.4f} ms/sim CPU")

    phases = fields[0]
    bha.simulate(m, phases)
    ws, cs = timed(lambda: bha.simulate(m, phases), repeat=args.calls)
    print(f"simulate, one call: {ws * 1e6:.1f} µs wall, {cs * 1e6:.1f} µs CPU")

    if args.server:
        figures = server_figures(args.server, args.morphology, args.fields)
        t = figures["morphologies"][0] if "morphologies" in figures else figures[0]
        batch = t["batch"]
        print(f"bha-server bench sim --batch 4: {batch['run_ms_per_sim']:.4f} ms/sim wall, "
              f"{batch.get('run_cpu_ms_per_sim')} ms/sim CPU ({batch.get('path')})")
        print(f"  → Python/Rust per simulation: wall {w1 * 1e3 / args.fields / batch['run_ms_per_sim']:.3f}, "
              f"CPU {c1 * 1e3 / args.fields / batch['run_cpu_ms_per_sim']:.3f}")
        run_ms = t["run_ms_per_sim"]
        run_cpu = t.get("run_cpu_ms_per_sim")
        print(f"bha-server bench sim, one run on a prepared world: {run_ms * 1e3:.1f} µs wall, "
              f"{run_cpu * 1e3:.1f} µs CPU")
        print(f"  → simulate's overhead over the Rust call: {ws * 1e6 - run_ms * 1e3:.1f} µs wall, "
              f"{cs * 1e6 - run_cpu * 1e3:.1f} µs CPU")
    else:
        print("no bha-server (BHA_SERVER or --server): the Rust figures are not compared")


if __name__ == "__main__":
    main()
