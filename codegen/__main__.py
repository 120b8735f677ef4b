"""``python -m railsim.codegen [FOLDER]``: rebuild the generated code (``make generate``)."""

import sys
import time

from .generate import ROOT, write


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    start = time.perf_counter()
    folder = write(argv[0] if argv else ROOT / "generated")
    print(f"generated {folder} in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
