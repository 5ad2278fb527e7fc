"""`python -m shadertoy_local`."""

import sys

from .cli import main

sys.exit(main())
