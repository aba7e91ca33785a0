"""The README's statistics table: the paper's line and circle, GA-based methods, many seeds.

    python benchmarks/study_paper.py                     # seeds 0..99 on 2 local processes
    python benchmarks/study_paper.py --seeds 0:20 --workers 1

Writes benchmarks/results/study_paper.{csv,json,md,png} (records, summary, table, figure):
the paper's set-up (weights, start configuration, 20 via points as given, Table 1's GA budget),
sequential formulation, success at 1e-9 m per via point.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import io
import time
from pathlib import Path

import planar_redundant as pr
from planar_redundant._io import atomic_write_bytes, atomic_write_text
from planar_redundant.studies.study import ignore_sigint, parse_seeds

try:
    from benchmarks._report import load, provenance, speed_probe
except ImportError:  # run as a script from benchmarks/
    from _report import load, provenance, speed_probe  # type: ignore[no-redef]

RESULTS = Path(__file__).resolve().parent / "results"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", default="0:100", help="a:b, an integer or a comma list (default 0:100)")
    parser.add_argument("--workers", type=int, default=2, help="local processes (1: serial; default 2)")
    parser.add_argument("--methods", default="ga,gps,gps+smooth")
    parser.add_argument(
        "--out", type=Path, default=RESULTS, help="directory for study_paper.* (default benchmarks/results)"
    )
    args = parser.parse_args(argv)
    seeds = parse_seeds(args.seeds)
    methods = args.methods.split(",")
    head = provenance()
    before = f"load average before: {load()}; speed probe {speed_probe()}"
    start = time.perf_counter()
    if args.workers > 1:
        with cf.ProcessPoolExecutor(args.workers, initializer=ignore_sigint) as pool:
            result = pr.study(None, None, methods=methods, seeds=seeds, executor=pool)
    else:
        result = pr.study(None, None, methods=methods, seeds=seeds)
    wall = time.perf_counter() - start
    table = result.to_markdown()
    n = len(result.records)
    text = "\n".join(
        [
            "# Seed study of the paper's line and circle",
            "",
            *head,
            f"- {before}; after: {load()}",
            f"- {n} plans (seeds {args.seeds}, methods {', '.join(methods)}, sequential formulation, Table 1's GA budget, the paper's weights "
            f"and start, deviation=None) on {args.workers} process(es): {wall:.0f} s wall, {n / wall:.2f} plans/s",
            "",
            "Success: every via point within 1e-9 m. Median [q25, q75] over the seeds; worst: the largest max error over the seeds; "
            "time is each plan's wall time in its worker.",
            "",
            table,
            "",
        ]
    )
    print(text)
    result.save(args.out, name="study_paper")
    # save() wrote study_paper.md with the bare table; replace it by the table with its provenance.
    atomic_write_text(args.out / "study_paper.md", text)
    fig = result.figure()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    atomic_write_bytes(args.out / "study_paper.png", buffer.getvalue())
    print(f"wrote {args.out}/study_paper.csv, .json, .md, .png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
