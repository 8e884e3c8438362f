"""`python -m sph ...` is the `sph` command (sph.cli)."""
from .cli import main

main()
