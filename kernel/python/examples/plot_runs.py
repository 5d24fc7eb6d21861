# SPDX-License-Identifier: MIT
"""Every run under a folder into pandas, and a figure of evaluation return over env steps:
the mean over seeds per method and task, with +/- 1 std."""
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt

import xplore

runs = xplore.load_runs(sys.argv[1])
output = sys.argv[2] if len(sys.argv) > 2 else "runs.png"
fig, ax = plt.subplots(figsize=(6, 4))
for (task, method), group in runs.groupby(["task", "method"]):
    curve = group.groupby("env_steps")["eval_return"].agg(["mean", "std"]).fillna(0)
    ax.plot(curve.index, curve["mean"], label=f"{method} on {task}")
    ax.fill_between(curve.index, curve["mean"] - curve["std"], curve["mean"] + curve["std"], alpha=0.2)
ax.set_xlabel("env steps")
ax.set_ylabel("evaluation return")
ax.legend()
fig.savefig(output, dpi=100, bbox_inches="tight")
print(f"{runs['run_dir'].nunique()} runs -> {output}")
