"""Build the project's FMUs into dist/ (python build_fmus.py [--dest DIR])."""

import argparse
from pathlib import Path

from tecs_cosim.build import build_all

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--dest", type=Path, default=Path(__file__).parent / "dist", help="output folder")
    args = parser.parse_args()
    for fmu in build_all(Path(__file__).parent, args.dest):
        print(f"built {fmu}")
