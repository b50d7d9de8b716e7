"""``python -m closure``: the `closure` command."""

import os
import sys


def _drop_cwd_from_path():
    # `python -m` puts the current directory first on sys.path, so a file there named like a module
    # that closure imports later (oracles, tqdm, matplotlib, a plug-in named in a case file) would
    # be imported from wherever the command runs: next to a case file someone sent. Keep that entry
    # only where closure itself was found (a source checkout); the `closure` script never has it.
    if not sys.path:
        return
    first = os.path.abspath(sys.path[0] or os.curdir)
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if first == os.path.abspath(os.getcwd()) and first != here:
        del sys.path[0]


_drop_cwd_from_path()

from .cli import main  # noqa: E402

sys.exit(main())
