"""The ``des-robot`` command line: check, render (and the subcommands later layers add)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import Any

from des_robot.errors import DeclarationError, ModelLoadError

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def format_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """Plain-text table with aligned columns (cells may hold several lines)."""
    cells = [[str(c) for c in headers]] + [[str(c) for c in r] for r in rows]
    widths = [max(max(len(x) for x in row[i].split("\n")) for row in cells)
              for i in range(len(headers))]
    out = []
    for n, row in enumerate(cells):
        out.append("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
        if n == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


def error(problem: str | BaseException, code: int = EXIT_BAD_INPUT) -> int:
    """Print ``problem`` as one ``error: ...`` line on stderr and return ``code``.

    Every subcommand reports bad input this way; an error that lists several problems is
    printed on one line.
    """
    one = getattr(problem, "one_line", None)
    text = one() if callable(one) else str(problem)
    print(f"error: {text}".replace("\n", " "), file=sys.stderr)
    return code



def _cmd_check(args: argparse.Namespace) -> int:
    from des_robot.loader import load_checks

    try:
        found = load_checks(args.model)
    except ModelLoadError as exc:
        return error(str(exc))
    results = []
    for check in found:
        try:
            results.append(check.run())
        except (ValueError, TypeError) as exc:  # a check naming unknown states, say
            return error(f"{args.model}: check {check.name!r} could not run: {exc}")
    rows = [(r.subject, r.check, "pass" if r.passed else "FAIL",
             "" if r.passed else r.detail) for r in results]
    print(format_table(("object", "check", "result", "witness / reason"), rows))
    failed = sum(not r.passed for r in results)
    print(f"\n{len(results) - failed} of {len(results)} checks passed")
    return EXIT_FAILED if failed else EXIT_OK


def _render_targets(path: str) -> list[Any]:
    from des_robot.loader import load_file
    from des_robot.model import collect

    models, loose, _ = collect(vars(load_file(path)))
    objs: list[Any] = []
    for m in models:
        objs += [m.automaton, *m.tables.values()]
    objs += loose
    if not objs:
        raise ModelLoadError(f"{path}: nothing to render (no Model, Automaton or "
                             f"DecisionTable at module level)")
    return objs


def _cmd_render(args: argparse.Namespace) -> int:
    from des_robot.diagram import FORMATS, have_dot, write

    formats = [f.strip() for part in args.format for f in part.split(",") if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        return error(f"--format {bad[0]!r} must be one of {list(FORMATS)!r}")
    try:
        objs = _render_targets(args.model)
    except ModelLoadError as exc:
        return error(str(exc))
    images = [f for f in formats if f in ("svg", "png", "pdf")]
    if images and not have_dot():
        print(f"note: Graphviz's 'dot' program is missing, so {images} are skipped; install it "
              f"with 'apt-get install graphviz' (DOT and Mermaid are still written)",
              file=sys.stderr)
        formats = [f for f in formats if f not in images]
    written = []
    for obj in objs:
        for fmt in formats:
            path = write(obj, args.out, fmt)
            if path is not None:
                written.append(path)
                print(path)
    if not written:
        return error(f"no file written: none of {formats} applies to {args.model}")
    return EXIT_OK


def _add_check(sub: Any) -> None:
    p = sub.add_parser(
        "check", help="validate a model file and run the checks it declares",
        description="Load MODEL.py by path, run every validation rule and declared check, and "
                    "print one line per check. Exit 0: all pass; 1: a check failed; 2: the "
                    "input could not be used.",
        epilog="example:\n  des-robot check models/labmate.py",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model", help="path of a Python model file")
    p.set_defaults(func=_cmd_check)


def _add_render(sub: Any) -> None:
    p = sub.add_parser(
        "render", help="draw a model's automata and tables into files",
        description="Write one file per automaton and decision table of MODEL.py, named after "
                    "the object, and print the paths. Image formats need Graphviz's 'dot'.",
        epilog="examples:\n  des-robot render models/labmate.py --out out\n"
               "  des-robot render models/labmate.py --out out --format dot --format md",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model", help="path of a Python model file")
    p.add_argument("--out", default="out", help="output directory (default: out)")
    p.add_argument("--format", action="append", default=None, metavar="FMT",
                   help="svg, png, pdf, dot, mermaid or md; repeat or comma-separate "
                        "(default: svg,dot,mermaid,md)")
    p.set_defaults(func=_cmd_render)


def _optional_registrars() -> list[Callable[[Any], None]]:
    """Subcommands of higher layers, registered when their modules exist."""
    regs: list[Callable[[Any], None]] = []
    for module in ("des_robot.cli_run", "des_robot.tolerance.cli", "des_robot.timing.cli",
                   "des_robot.paper"):
        try:
            mod = __import__(module, fromlist=["register"])
        except ModuleNotFoundError as exc:
            missing = exc.name or ""
            if not (module == missing or module.startswith(missing + ".")):
                raise  # the module exists but something it imports is missing
            continue
        regs.append(mod.register)
    return regs


def build_parser() -> argparse.ArgumentParser:
    """The top-level argument parser."""
    parser = argparse.ArgumentParser(
        prog="des-robot",
        description="Discrete-event-systems modeling for sensor-based robot control: declare a "
                    "robot's behaviour in a Python model file, then check, draw, simulate and "
                    "time it.",
        epilog="examples:\n  des-robot check models/labmate.py\n"
               "  des-robot render models/labmate.py --out out",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    from des_robot import __version__

    parser.add_argument("--version", action="version", version=f"des-robot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    _add_check(sub)
    _add_render(sub)
    for register in _optional_registrars():
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    if getattr(args, "format", "absent") is None:
        args.format = ["svg,dot,mermaid,md"]
    try:
        code: int = args.func(args)
    except DeclarationError as exc:
        return error(exc)
    except BrokenPipeError:  # pragma: no cover - e.g. piped into head
        return EXIT_OK
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
