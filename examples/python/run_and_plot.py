"""Run a scenario from Python and plot its trajectory with matplotlib.

    pip install ./python matplotlib
    python examples/python/run_and_plot.py [SCENARIO] [--out run.png]
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt

import soar

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("scenario", nargs="?", default="scenarios/thesis-albatross-uav-log-shear.ron")
parser.add_argument("--duration", type=float, default=60.0, help="seconds to fly")
parser.add_argument("--out", default="run.png")
args = parser.parse_args()

result = soar.run(args.scenario, duration_s=args.duration)
t = result.trajectory["t_s"]
print(f"{result.summary['scenario']}: {result.summary['end_reason']}, "
      f"sustained: {result.summary['sustained']} ({result.summary['sustained_reason']})")

fig, (ax_h, ax_v, ax_e) = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
ax_h.plot(t, result.trajectory["altitude_m"])
ax_h.set_ylabel("height, m")
ax_v.plot(t, result.trajectory["airspeed_mps"], label="airspeed")
ax_v.plot(t, result.trajectory["groundspeed_mps"], label="ground speed")
ax_v.set_ylabel("speed, m/s")
ax_v.legend()
ax_e.plot(t, result.trajectory["energy_air_j"] / 1e3)
ax_e.set_ylabel("air-relative energy, kJ")
ax_e.set_xlabel("time, s")
fig.suptitle(result.summary["scenario"])
fig.tight_layout()
fig.savefig(args.out, dpi=120)
print(f"wrote {args.out}")
