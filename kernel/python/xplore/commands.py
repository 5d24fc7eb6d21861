# SPDX-License-Identifier: MIT
"""Manifests and sweeps from Python, on the same kernel as the command line.

``run`` and ``sweep`` start the package's own ``xplore`` program (``bin/xplore`` beside the
package), so a run made from Python is the run ``xplore run`` makes: the same folder, files
and checks, in a process of its own (a plugin that crashes cannot take the interpreter
with it, and Ctrl-C stops the run as it does in a terminal). Overrides are ``--set``
values: ``{"trainer.total_steps": 2000, "explorer": {"id": "qxplore-v1"}}``.
"""
import os
import subprocess
from pathlib import Path
from typing import Iterable, Mapping, Optional, Sequence, Union

from . import plugins
from .env import _toml

Overrides = Union[None, Mapping[str, object], Iterable[str]]


class RunError(RuntimeError):
    """The command line stopped with an error; ``returncode`` and ``output`` say what it printed."""

    def __init__(self, command: Sequence[str], returncode: int, output: str):
        tail = "\n".join(output.strip().splitlines()[-20:])
        super().__init__(f"xplore {command[1]} exited with status {returncode}:\n{tail}")
        self.command, self.returncode, self.output = list(command), returncode, output


def _sets(overrides: Overrides):
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        items = [f"{key}={_toml(value)}" for key, value in overrides.items()]
    else:
        items = list(overrides)
    out = []
    for item in items:
        out += ["--set", item]
    return out


def _call(args, echo: bool) -> str:
    # the package's bin/xplore finds the package's plugins beside it, as an installed one does
    command = [plugins.command_line()] + [str(a) for a in args]
    lines = []
    with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as p:
        for line in p.stdout:
            lines.append(line)
            if echo:
                print(line, end="", flush=True)
    output = "".join(lines)
    if p.returncode != 0:
        raise RunError(command, p.returncode, output)
    return output


def run(manifest: Union[str, os.PathLike], overrides: Overrides = None, *, force: bool = False,
        echo: bool = False) -> Path:
    """Trains the experiment of a manifest, as ``xplore run MANIFEST --set ...``; returns
    its run folder (``<run.output>/<run.name>/seed<run.seed>``). ``force`` replaces a run
    folder that exists; ``echo`` prints the command's output as it comes."""
    args = ["run", manifest] + _sets(overrides) + (["--force"] if force else [])
    if not echo:
        args += ["--set", "trainer.progress=false"]
    output = _call(args, echo)
    for line in output.splitlines():
        line = line.strip()
        if line.startswith("metrics: "):
            return Path(line[len("metrics: "):]).parent
    raise RunError(["xplore", "run"], 0, output + "\n(no 'metrics:' line: where the run went is unknown)")


def sweep(sweep_file: Union[str, os.PathLike], overrides: Overrides = None, *, jobs: Optional[int] = None,
          seeds: Optional[Iterable[int]] = None, output: Optional[Union[str, os.PathLike]] = None,
          backend: str = "local", echo: bool = False) -> Path:
    """Every run of a sweep, as ``xplore sweep SWEEP.toml``; returns the sweep's folder,
    which ``xplore.load_runs`` reads. Submitting again skips finished runs and resumes
    interrupted ones."""
    args = ["sweep", sweep_file, "--backend", backend] + _sets(overrides)
    if jobs is not None:
        args += ["--jobs", int(jobs)]
    if seeds is not None:
        args += ["--seeds", ",".join(str(int(s)) for s in seeds)]
    if output is not None:
        args += ["--output", output]
    out = _call(args, echo)
    for line in out.splitlines():
        # "sweep NAME: N runs, M to run, J at a time -> DIR"
        if line.startswith("sweep ") and " -> " in line:
            return Path(line.rsplit(" -> ", 1)[1].strip())
    raise RunError(["xplore", "sweep"], 0, out + "\n(no '-> DIR' line: where the sweep went is unknown)")
