"""``python -m redik``: the same command line as ``redik``."""

from .cli import main

raise SystemExit(main())
