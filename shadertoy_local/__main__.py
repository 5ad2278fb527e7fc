"""`python -m shadertoy_local`."""

import sys

from shadertoy_local.cli import main

sys.exit(main())
