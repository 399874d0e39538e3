"""What the table scripts (loss_table.py, sensing_table.py) share: their common
options and the format of a cell."""
import argparse


def parser(doc, out):
    """The options of every table script: --cli, --scene, --seeds, and --out defaulting to `out`."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default="build/bin/gibbsflock")
    ap.add_argument("--scene", default="scenarios/doors.yaml")
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--out", default=out)
    return ap


def cell(v, fmt="%.3f"):
    """A figure of the table; "–" for one never measured (a distance with nothing in range)."""
    return "–" if v is None else fmt % v
