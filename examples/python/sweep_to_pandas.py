"""A parameter sweep, run in parallel in Rust, read into pandas.

    pip install ./python pandas
    python examples/python/sweep_to_pandas.py
"""

import soar

# Sachs' albatross (a plain glide, scenarios/sachs-albatross-log-shear.ron) over reference wind
# speeds and start airspeeds: the cross product, 5 x 3 cases, on every core.
result = soar.sweep(
    "scenarios/sachs-albatross-log-shear.ron",
    {"wind.reference.speed_mps": (6.0, 14.0, 2.0), "initial.airspeed_mps": (14.0, 18.0, 2.0)},
    duration_s=10.0,
)
frame = result.to_pandas()
print(f"{len(result)} cases, results in {result.path}")
print(frame[["wind.reference.speed_mps", "initial.airspeed_mps", "end_reason", "end_time_s"]])
print(frame.groupby("wind.reference.speed_mps")["end_time_s"].mean())
