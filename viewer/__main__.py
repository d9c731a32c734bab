"""``python -m viewer``: the splineview command line."""

from viewer.cli import main

raise SystemExit(main())
