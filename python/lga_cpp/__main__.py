"""``python -m lga_cpp ...`` is the same as the ``lga`` command."""

from .cli import main

raise SystemExit(main())
