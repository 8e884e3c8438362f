"""The `sph` command, from the Python module: the console script that
`pip install ./crates/sph-py` installs, and `python -m sph`. It runs the same
Rust code as `cargo run --release -p sph-cli --` (`sph check`, `sph run`,
`sph bench`), compiled once with the module."""
import sys

from . import _core


def main(argv=None) -> None:
    args = sys.argv[1:] if argv is None else list(argv)
    sys.exit(_core.cli(["sph", *args]))


if __name__ == "__main__":
    main()
