"""python -m runtime: the simulate command."""
import sys

from .cli import main

sys.exit(main())
