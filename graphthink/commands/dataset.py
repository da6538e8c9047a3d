"""`graphthink dataset alfred|long|novel|composed|virtualhome|skill|replan --out FILE`: generate a JSONL task set
(schema: docs/datasets.md), or the LLM replanner's training rows (`replan --from ROWS`)."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Iterable, Iterator
from dataclasses import replace
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from graphthink.datasets.rows import Row
    from graphthink.replanning.distill import ReplanRow

NAMES = ("alfred", "long", "novel", "composed", "virtualhome", "skill", "replan")


# composed-only options and their defaults (the parser's and _misplaced's one source)
COMPOSED_ONLY = {"parts": "1,2,2,3", "paraphrase": 0.5, "chain": 0.0, "fuse": 0.0, "double": 0.0,
                 "slice_say": 0.0, "cut_first": 0.0}
FLAGS = {"slice_say": "--slice", "cut_first": "--cut-first"}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("dataset", help="generate a task dataset (ALFRED splits, long-horizon, novel tasks)",
                       description=__doc__)
    p.add_argument("kind", choices=NAMES, help="alfred: ALFRED's 7 task types; long: 17 composed types "
                   "(7-12 subtasks); novel: 10 types with alfred_novel.gt's new skills; composed: 2-3 of the 7 "
                   "types joined in one train-scene task (training data); virtualhome: the VirtualHome train side "
                   "(annotated programs, programs with goals derived in the simulator, augmented variants) or its "
                   "test split as it is; skill: rows for the task types a domain extending virtualhome.gt adds "
                   "(--domain, required), over the train programs' scenes (examples/new_skill); replan: the LLM "
                   "replanner's training rows, the rule replanner's decisions in the closed-loop episodes of the "
                   "rows of --from (use train-split rows)")
    p.add_argument("--out", required=True, help="output JSONL file (written atomically)")
    p.add_argument("--split", default=None, choices=("train", "valid_seen", "valid_unseen", "test"),
                   help="alfred: ALFRED split (default train), scenes as ALFRED splits them; virtualhome: train "
                   "(default) or test")
    p.add_argument("--no-augment", action="store_true", help="virtualhome train: no augmented variants")
    p.add_argument("--domain", default=None,
                   help="virtualhome train: write the plans in this cross-domain layer's subtasks (e.g. "
                        "domains/alfred_virtualhome.gt), keeping those that still reach the goal; skill: the "
                        "domain whose new task types to write")
    p.add_argument("--hold-out", default="", metavar="CLASSES",
                   help="skill: object classes never bound (comma-separated), to test the skill on them later")
    p.add_argument("--n", type=int, default=None, help="number of tasks (default: 3500 / 820 / 821, long 1396, "
                   "novel 400)")
    p.add_argument("--seed", type=int, default=0, help="generation seed (same seed, same file)")
    p.add_argument("--parts", default=COMPOSED_ONLY["parts"],
                   help="composed: parts per task, in turn (default 1,2,2,3)")
    p.add_argument("--paraphrase", type=float, default=COMPOSED_ONLY["paraphrase"],
                   help="composed: share of parts said in our own phrasing (default 0.5)")
    p.add_argument("--chain", type=float, default=COMPOSED_ONLY["chain"],
                   help="composed: share of clauses that chain two types on one object (an object put in a "
                        "container, then the container moved; default 0)")
    p.add_argument("--fuse", type=float, default=COMPOSED_ONLY["fuse"],
                   help="composed: share of chains said in one clause ('Bring a warm egg in a bowl to the table'; "
                        "default 0)")
    p.add_argument("--double", type=float, default=COMPOSED_ONLY["double"],
                   help="composed: share of treated objects given two treatments (cleaned and heated, or cleaned "
                        "and cooled; default 0)")
    p.add_argument("--slice", type=float, default=COMPOSED_ONLY["slice_say"], dest="slice_say",
                   help="composed: share of clauses on a slice that say the slicing ('Cut a potato into slices, "
                        "heat one of them and put it on the plate'; default 0)")
    p.add_argument("--cut-first", type=float, default=COMPOSED_ONLY["cut_first"],
                   help="composed: share of rows that cut all their slices first, said in a lead clause ('First cut "
                        "up a potato and an apple. Then ...'; default 0)")
    p.add_argument("--tools", choices=("drawn", "first"), default=None,
                   help="alfred, long, novel, composed: which of a scene's tools (its knives) a GT plan uses: one "
                        "drawn per row (default), or always the plan search's first (ButterKnife in every train "
                        "kitchen: the data of the shipped planner's first two stages)")
    p.add_argument("--from", dest="source", default=None, metavar="ROWS",
                   help="replan: the dataset rows (JSONL of `graphthink dataset`) whose episodes to run")
    p.add_argument("--noise", default=None, metavar="MISS,WRONG",
                   help="replan: seeded perception noise in the episodes' world (e.g. 0.5,0.3; default none)")
    p.add_argument("--keep-per-revise", type=float, default=1.0,
                   help="replan: at most this many checkpoint KEEPs per revision of an episode (default 1)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


_TERMINATED = threading.Event()


def _note_terminate(signum: int, frame: FrameType | None) -> None:
    """SIGTERM is noted here and acted on between rows (`_until_terminated`): a handler that raised could fire
    inside a destructor, where Python prints the exception, ignores it and writes the file anyway."""
    _TERMINATED.set()


def _until_terminated(rows: Iterable[Row]) -> Iterator[Row]:
    """The rows, stopped as Ctrl-C stops them (KeyboardInterrupt) once SIGTERM has been noted."""
    for row in rows:
        if _TERMINATED.is_set():
            raise KeyboardInterrupt
        yield row
    if _TERMINATED.is_set():
        raise KeyboardInterrupt


def _write(out: str, rows: Iterable[Row | ReplanRow]) -> int | None:
    """Write the rows to `out` (atomically); None when Ctrl-C or SIGTERM stopped it (no file is left behind)."""
    from graphthink.datasets.rows import write_rows

    try:
        return write_rows(out, _until_terminated(rows))
    except KeyboardInterrupt:  # write_rows has removed its temporary file
        print("interrupted", file=sys.stderr)
        return None


def _misplaced(args: argparse.Namespace) -> str | None:
    """The first option given that the dataset kind ignores (composed-only options elsewhere, --tools for
    virtualhome, --no-augment outside virtualhome), as the user wrote it."""
    if args.kind != "composed":
        for name, default in COMPOSED_ONLY.items():
            if getattr(args, name) != default:
                return FLAGS.get(name, f"--{name}")
    if args.kind == "virtualhome" and args.tools is not None:
        return "--tools"
    if args.kind != "virtualhome" and args.no_augment:
        return "--no-augment"
    if args.kind != "skill" and args.hold_out:
        return "--hold-out"
    if args.kind == "skill" and (args.tools is not None or args.split is not None):
        return "--tools" if args.tools is not None else "--split"
    if args.kind != "replan":
        for value, flag in ((args.source, "--from"), (args.noise, "--noise")):
            if value is not None:
                return flag
        if args.keep_per_revise != 1.0:
            return "--keep-per-revise"
    else:
        for value, flag in ((args.split, "--split"), (args.tools, "--tools"), (args.domain, "--domain"),
                            (args.n, "--n")):
            if value is not None:
                return flag
    return None


def run(args: argparse.Namespace) -> int:
    from graphthink.datasets.compose import generate_composed
    from graphthink.datasets.generators import DEFAULT_N, Stats, generate, spec_for

    signal.signal(signal.SIGTERM, _note_terminate)  # as Ctrl-C: the partial temporary file is removed
    misplaced = _misplaced(args)
    if misplaced:
        print(f"graphthink dataset: error: {misplaced} does not apply to '{args.kind}'; drop it", file=sys.stderr)
        return 2
    if args.kind == "virtualhome":
        return _virtualhome(args)
    if args.kind == "skill":
        return _skill(args)
    if args.kind == "replan":
        return _replan(args)
    if args.domain is not None:
        print("graphthink dataset: error: --domain applies to 'virtualhome' only", file=sys.stderr)
        return 2
    if args.split == "test":
        print("graphthink dataset: error: --split test applies to 'virtualhome' only", file=sys.stderr)
        return 2
    if args.split is not None and args.kind != "alfred":
        print(f"graphthink dataset: error: --split applies to 'alfred' only ('{args.kind}' has one fixed scene "
              "set); drop --split", file=sys.stderr)
        return 2
    name = (args.split or "train") if args.kind == "alfred" else args.kind
    n = (1000 if name == "composed" else DEFAULT_N[name]) if args.n is None else args.n
    if n < 1:
        print(f"graphthink dataset: error: --n {n}: must be at least 1", file=sys.stderr)
        return 2
    if Path(args.out).is_dir():
        print(f"graphthink dataset: error: --out {args.out}: is a directory; give a .jsonl file path", file=sys.stderr)
        return 2
    stats = Stats()
    drawn = args.tools != "first"
    try:
        parts = tuple(int(x) for x in args.parts.split(","))
    except ValueError:
        parts = ()
    if not parts or not all(1 <= k <= 3 for k in parts) or not 0 <= args.paraphrase <= 1 \
            or not all(0 <= x <= 1 for x in (args.chain, args.fuse, args.double, args.slice_say, args.cut_first)):
        print("graphthink dataset: error: --parts must list numbers 1-3 (e.g. 2,3) and --paraphrase, --chain, "
              "--fuse, --double, --slice and --cut-first lie in [0, 1]", file=sys.stderr)
        return 2
    rows = generate_composed(n, args.seed, parts, progress=not args.quiet, stats=stats,
                             paraphrase=args.paraphrase, chain=args.chain, fuse=args.fuse,
                             double=args.double, slice_say=args.slice_say,
                             cut_first=args.cut_first, tools=drawn) if name == "composed" else \
        generate(replace(spec_for(name), draw_tools=drawn), n, args.seed, progress=not args.quiet, stats=stats)
    count = _write(args.out, rows)
    if count is None:
        return 130
    rejected = ", ".join(f"{k}: {v}" for k, v in sorted(stats.rejected.items())) or "none"
    print(f"wrote {count} tasks to {args.out} (candidates rejected: {rejected})")
    return 0


def _virtualhome(args: argparse.Namespace) -> int:
    from graphthink.datasets.virtualhome_rows import rows
    from graphthink.domain import load_domain

    split = args.split or "train"
    if split not in ("train", "test"):
        print(f"graphthink dataset: error: --split {split}: virtualhome has train and test", file=sys.stderr)
        return 2
    if Path(args.out).is_dir():
        print(f"graphthink dataset: error: --out {args.out}: is a directory; give a .jsonl file path", file=sys.stderr)
        return 2
    path = "domains/virtualhome.gt"
    if args.domain is not None and split != "train":
        print("graphthink dataset: error: --domain applies to the virtualhome train side only", file=sys.stderr)
        return 2
    if args.domain is not None:
        from graphthink.datasets.virtualhome_rows import cross_domain_rows

        out = cross_domain_rows(load_domain(path), load_domain(args.domain), args.domain,
                                augment=not args.no_augment)
    else:
        out = rows(load_domain(path), path, split, augment=not args.no_augment)
    if args.n is not None:
        from itertools import islice

        out = islice(out, args.n)
    count = _write(args.out, out)
    if count is None:
        return 130
    print(f"wrote {count} VirtualHome {split} tasks to {args.out}")
    return 0


def _skill(args: argparse.Namespace) -> int:
    from itertools import islice

    from graphthink.datasets.skill_rows import (
        BASES,
        SkillError,
        alfred_skill_rows,
        base_of,
        check_hold_out,
        new_task_types,
        skill_rows,
    )
    from graphthink.domain import load_domain, resource

    if args.domain is None:
        print("graphthink dataset: error: skill needs --domain, the domain that adds the skill (e.g. "
              "examples/new_skill/virtualhome_dress.gt)", file=sys.stderr)
        return 2
    if Path(args.out).is_dir():
        print(f"graphthink dataset: error: --out {args.out}: is a directory; give a .jsonl file path", file=sys.stderr)
        return 2
    if args.n is not None and args.n < 1:
        print(f"graphthink dataset: error: --n {args.n}: must be at least 1", file=sys.stderr)
        return 2
    hold_out = [c for c in args.hold_out.split(",") if c]
    try:
        domain = load_domain(args.domain)
        which = base_of(domain)
        base = load_domain(resource(BASES[which]))
        tasks = new_task_types(domain, base)
        if which == "alfred" and hold_out:
            raise SkillError("--hold-out applies to VirtualHome skills; ALFRED's generator binds objects per scene")
        check_hold_out(domain, tasks, hold_out)
    except SkillError as e:
        print(f"graphthink dataset: error: {e}", file=sys.stderr)
        return 2
    if which == "alfred":
        out = alfred_skill_rows(args.domain, tasks, args.n or 50 * len(tasks), args.seed, progress=not args.quiet)
    else:
        out = skill_rows(domain, args.domain, tasks, hold_out=hold_out, seed=args.seed, progress=not args.quiet)
        out = out if args.n is None else islice(out, args.n)
    count = _write(args.out, out)
    if count is None:
        return 130
    if count == 0:
        print(f"graphthink dataset: error: no row of {args.domain}'s new task types reaches its goal in the "
              "train scenes; check the task's critical subtasks and goal", file=sys.stderr)
        return 1
    print(f"wrote {count} skill rows to {args.out}")
    return 0


def _replan(args: argparse.Namespace) -> int:
    from collections import Counter

    from graphthink.datasets.rows import DatasetError, check_rows, output_problem, read_rows
    from graphthink.domain import load_domain, resource
    from graphthink.replanning.distill import replan_rows
    from graphthink.replanning.episodes import parse_noise

    def fail(message: str) -> int:
        print(f"graphthink dataset: error: {message}", file=sys.stderr)
        return 2

    if args.source is None:
        return fail("replan needs --from ROWS, the dataset rows whose episodes to run (e.g. the output of "
                    "`graphthink dataset alfred --split train`)")
    if not Path(args.source).is_file():
        return fail(f"--from {args.source}: no such file")
    problem = output_problem(args.out, args.source)
    if problem:
        return fail(problem)
    if not 0 <= args.keep_per_revise < float("inf"):
        return fail(f"--keep-per-revise {args.keep_per_revise}: must be a finite number, 0 or more")
    try:
        noise = parse_noise(args.noise, 0)
        rows = read_rows(args.source)
        domains = sorted({r.domain for r in rows})
        if len(domains) != 1:
            return fail(f"--from {args.source}: the rows name {len(domains)} domains ({', '.join(domains)}); "
                        "the closed loop runs one")
        domain = load_domain(resource(domains[0]))
        if "alfred" not in domain.translations:
            return fail(f"--from {args.source}: the rows' domain {domains[0]} has no 'translate alfred' block, so "
                        "the ALFRED world cannot run their episodes (use ALFRED rows, e.g. `graphthink dataset "
                        "alfred --split train`)")
        check_rows(domain, rows, args.source)
    except (ValueError, DatasetError) as e:
        return fail(str(e))
    stats: Counter[str] = Counter()
    levels = (noise.miss, noise.wrong_relation) if noise else None
    out = replan_rows(domain, rows, levels, args.keep_per_revise, args.seed, progress=not args.quiet, stats=stats)
    if _write(args.out, out) is None:
        return 130
    print(f"wrote {stats['keep'] + stats['revise']} replanner rows to {args.out} (REVISE {stats['revise']}, KEEP "
          f"{stats['keep']}; from {stats['episodes']} episodes, {stats['failed episodes']} of which missed the goal "
          "and gave none)")
    return 0
