"""``python -m closure``: the `closure` command.

The current folder is dropped from sys.path before closure imports anything (see
`closure._safe_path` in closure/__init__.py, which runs first): a module next to a case file is
never imported. The `closure` script and ``python -P -m closure`` never have it on the path.
"""

import sys

from closure.cli import main

sys.exit(main())
