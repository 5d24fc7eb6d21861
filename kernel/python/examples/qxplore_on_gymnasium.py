# SPDX-License-Identifier: MIT
"""QXplore trains on Gymnasium's Pendulum-v1 from a manifest; its runs come back as pandas.
   python qxplore_on_gymnasium.py [OUTPUT_DIR] [STEPS]"""
import sys
from pathlib import Path

import xplore

manifest = Path(__file__).resolve().parents[3] / "experiments" / "gymnasium" / "pendulum_qxplore.toml"
output = Path(sys.argv[1] if len(sys.argv) > 1 else "runs")
overrides = {"run.output": str(output.resolve())}
if len(sys.argv) > 2:  # a shorter run, as the test suite makes
    overrides.update({"trainer.total_steps": int(sys.argv[2]), "trainer.eval_every": int(sys.argv[2]) // 2})
run_dir = xplore.run(manifest, overrides, force=True)
runs = xplore.load_runs(run_dir)
print(runs[["env_steps", "eval_return", "qx/eval_return", "explorer/rx_mean"]].to_string(index=False))
