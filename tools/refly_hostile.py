"""Fly flights of a hostile campaign's table again with this checkout's code, and say how far each
rule's figure moved from the table's row: the check that a change of the models (the plant's
integration, for one) leaves a table's flights where they were, without flying the table again::

    python tools/refly_hostile.py campaigns/hostile.toml campaigns/results/hostile 612 189 0 1 2
    python tools/refly_hostile.py campaigns/hostile-fast.toml campaigns/results/hostile-fast 189 651

Each flight is flown as the campaign flies it (`campaign.hostile.run_flight`, in process: the FMI
run bit for bit) from the campaign file's seed and `[set]`, on `dist/airspeed-step.ssp` (build it
first with `python build_fmus.py`). Prints, per flight, the figures that moved and by how much,
then the largest move of each rule over the flights; exits 1 if a flight's pass differs from its
row's.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from tecs_cosim.campaign.hostile import PACKAGE, HostileCampaign, flown_case, run_flight
from tecs_cosim.campaign.run import load
from tecs_cosim.flight_properties import RULES
from tecs_cosim.hostile_flights import seeded_case


def main() -> int:
    """Fly the flights named on the command line; 1 if a pass differs from the table's."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("campaign", type=Path, help="the campaign file (its seed and [set])")
    parser.add_argument("results", type=Path, help="the campaign's --out folder (its cases.csv)")
    parser.add_argument("flights", type=int, nargs="+", help="flight numbers of the seed")
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    args = parser.parse_args()
    campaign = load(args.campaign)
    if not isinstance(campaign, HostileCampaign):
        parser.error(f"{args.campaign}: not a hostile campaign")
    with open(args.results / "cases.csv", newline="") as file:
        rows = {int(row["flight"]): row for row in csv.DictReader(file)}
    ssp = str((args.dist / f"{PACKAGE}.ssp").resolve())
    largest: dict[str, tuple[float, int]] = {}
    differ = []
    for i in args.flights:
        if i not in rows:
            print(f"flight {i}: not in the table")
            differ.append(i)
            continue
        case = flown_case(campaign, seeded_case(campaign.seed, i))
        task = {"ssp": ssp, "case": case.to_json(), "step": campaign.step, "engine": "python"}
        row, old = run_flight(task)["row"], rows[i]
        if str(row["passed"]) != old["passed"]:
            differ.append(i)
        moved = {}
        for rule in RULES:
            if old.get(rule, "") != "" and rule in row:
                moved[rule] = abs(float(row[rule]) - float(old[rule]))
                largest[rule] = max(largest.get(rule, (0.0, i)), (moved[rule], i))
        text = " ".join(f"{rule} {d:.1e}" for rule, d in moved.items() if d) or "no figure moved"
        print(f"flight {i} ({old['kind']}), passed {row['passed']} (table {old['passed']}): {text}")
    print("largest move of each rule's figure:")
    for rule, (d, i) in largest.items():
        print(f"  {rule}: {d:.2e} (flight {i})")
    if differ:
        print(f"passes differ from the table (or not in it): flights {differ}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
