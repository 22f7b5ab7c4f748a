"""yapss's own dynamic-soaring example, solved as the example sets it up, for `cargo xtask bench --yapss`.

The problem is the one `yapss/examples/dynamic_soaring.py` (yapss on PyPI) builds in its `setup()`:
Zhao's (2004) minimum wind-gradient loop as Darby et al. (2011) state it, LGL collocation on 50
segments of 6 nodes, IPOPT with exact second derivatives (CasADi's automatic differentiation),
IPOPT's own options (max_iter 500, print_level 3). It is imported, not copied: what is timed is
that example's setup and `Problem.solve()`, unchanged. Its `main()` also plots the solution; the
plot is left out (the timing is of the solve, soar's side writes its files but draws nothing).

Prints IPOPT's output, then one line `yapss-result {json}`: the optimum beta (the parameter, the
wind gradient in 1/s), the objective, IPOPT's status, and the driver's clocks (import of the
example module, setup, solve).
"""

import json
import sys
import time

started = time.perf_counter()
# The example imports matplotlib at module level; no window is ever opened here.
import matplotlib

matplotlib.use("Agg")
import yapss
from yapss.examples.dynamic_soaring import setup

imported = time.perf_counter()
problem = setup()
set_up = time.perf_counter()
solution = problem.solve()
solved = time.perf_counter()

sys.stdout.flush()
print(
    "yapss-result "
    + json.dumps(
        {
            "yapss_version": getattr(yapss, "__version__", "?"),
            "beta": float(solution.parameter[0]),
            "objective": float(solution.objective),
            "ipopt_status": int(solution.nlp_info.ipopt_status),
            "ipopt_status_message": str(solution.nlp_info.ipopt_status_message),
            "final_time_s": float(solution.phase[0].final_time),
            "import_s": imported - started,
            "setup_s": set_up - imported,
            "solve_s": solved - set_up,
        }
    ),
    flush=True,
)
