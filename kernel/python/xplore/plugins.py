# SPDX-License-Identifier: MIT
"""Where the package's plugins and command line are, and loading the plugins once."""
import os
import warnings
from pathlib import Path

from . import _core

PACKAGE_DIR = Path(__file__).resolve().parent


def plugin_folders():
    """The package's own plugin folder; XPLORE_PLUGIN_PATH's come after it (the kernel adds them)."""
    return [str(PACKAGE_DIR / _core.plugin_install_dir)]


def load():
    """Loads every plugin, the first time only (_core keeps count). A library that fails to
    load is a warning, once, as the command line reports it, and the rest load."""
    allow = os.environ.get("XPLORE_ALLOW_WRITABLE_PLUGINS", "") == "1"
    for failure in _core.load_plugins(plugin_folders(), allow):
        warnings.warn(f"xplore: a plugin did not load: {failure}", RuntimeWarning, stacklevel=3)


def command_line():
    """The `xplore` program that ships with the package (bin/xplore beside it)."""
    program = PACKAGE_DIR / "bin" / "xplore"
    if not program.exists():
        raise FileNotFoundError(f"xplore: the command line is not at {program}")
    return str(program)
