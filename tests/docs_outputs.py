"""The commands and outputs shown in README.md and docs/*.md, read, run and (with ``--write``) regenerated.

Three kinds of fenced block are read:

* ```` ```sh ````: every ``bcaco …`` line (continuations joined, comments dropped, ``a && b`` split) is a
  command that must run as written and exit 0;
* ```` ```console ````: ``$ bcaco …`` lines, each followed by what it prints (stdout, then stderr); the
  output shown must be what the command prints today;
* ```` ```pycon ````: a doctest (``>>>`` lines and their output).

The only normalisation is of timings (:func:`normalise`): the figures of a ``time_s`` line or field are
replaced by ``<t>`` on both sides, since they differ run by run. Everything else must match exactly.

The commands run in a scratch folder (:func:`make_workspace`) that holds what a fresh clone has: ``src``
(for the bundled files the examples name by path), and ``../shared/data`` when the project's optional data
folder is beside the checkout.

Regenerate the outputs shown after a change that alters them (from the clone's root)::

    .venv/bin/python -m tests.docs_outputs --write
"""

from __future__ import annotations

import argparse
import contextlib
import doctest
import io
import os
import re
import shlex
import tempfile
from dataclasses import dataclass
from pathlib import Path

from tests.helpers import PROJECT_ROOT, SHARED_DATA

README = PROJECT_ROOT / "README.md"
#: The pages whose blocks are read, in the order their commands run (README first).
PAGES = [README] + sorted((PROJECT_ROOT / "docs").glob("*.md"))

_TIME = re.compile(r"(time_s[ =:'\"]*\s*)(\d+(?:\.\d+)?(?:e-?\d+)?)(\s*\(stable after )?(\d+(?:\.\d+)?)?")


def normalise(text: str) -> str:
    """``text`` with the figures of ``time_s`` (and its ``stable after``) replaced by ``<t>``."""

    def repl(m: re.Match) -> str:
        out = m.group(1) + "<t>"
        if m.group(3):
            out += m.group(3) + ("<t>" if m.group(4) else "")
        return out

    return _TIME.sub(repl, text)


def _blocks(text: str, lang: str) -> list[tuple[int, int, str]]:
    """``(start, end, body)`` of every ```` ```lang ```` block, offsets of the body in ``text``."""
    return [
        (m.start(1), m.end(1), m.group(1))
        for m in re.finditer(rf"^```{lang}\n(.*?)^```", text, flags=re.S | re.M)
    ]


def sh_commands(text: str) -> list[str]:
    """Every ``bcaco …`` command of the ```` ```sh ```` blocks."""
    out = []
    for _, _, block in _blocks(text, "sh"):
        for line in block.replace("\\\n", " ").splitlines():
            line = re.split(r"\s#\s", f" {line} ", maxsplit=1)[0].strip()
            for part in line.split("&&"):
                part = " ".join(part.split())
                if part.startswith("bcaco "):
                    out.append(part)
    return out


@dataclass(frozen=True)
class Shown:
    """One ``$ command`` of a console block and the output shown under it."""

    page: Path
    command: str
    output: str


def console_commands(page: Path, text: str) -> list[Shown]:
    out = []
    for _, _, block in _blocks(text, "console"):
        for command, output in _split_console(block):
            out.append(Shown(page, command, output))
    return out


def _split_console(block: str) -> list[tuple[str, str]]:
    items: list[tuple[str, str]] = []
    lines = block.splitlines(keepends=True)
    k = 0
    while k < len(lines):
        line = lines[k]
        if not line.startswith("$ "):
            raise ValueError(f"console block: expected a '$ ' line, got {line!r}")
        command = line[2:].rstrip("\n")
        while command.endswith("\\"):
            k += 1
            command = command[:-1].rstrip() + " " + lines[k].strip()
        k += 1
        start = k
        while k < len(lines) and not lines[k].startswith("$ "):
            k += 1
        items.append((" ".join(command.split()), "".join(lines[start:k])))
    return items


def run_command(command: str, cwd: Path) -> tuple[int, str, str]:
    """Run ``bcaco …`` in this process from ``cwd``; (exit code, stdout, stderr)."""
    from bcaco import cli

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main(shlex.split(command)[1:])
    finally:
        os.chdir(here)
    return code, out.getvalue(), err.getvalue()


def make_workspace(root: Path) -> Path:
    """``root/work`` (the working directory of the commands) with ``src`` and ``root/shared/data``."""
    work = root / "work"
    work.mkdir(parents=True, exist_ok=True)
    (work / "src").symlink_to(PROJECT_ROOT / "src", target_is_directory=True)
    if SHARED_DATA.is_dir():
        (root / "shared").mkdir(exist_ok=True)
        (root / "shared" / "data").symlink_to(SHARED_DATA, target_is_directory=True)
    return work


class TimingChecker(doctest.OutputChecker):
    """doctest's comparison after :func:`normalise` on both sides."""

    def check_output(self, want: str, got: str, optionflags: int) -> bool:
        return super().check_output(normalise(want), normalise(got), optionflags)


def pycon_tests(page: Path, text: str) -> list[doctest.DocTest]:
    parser = doctest.DocTestParser()
    return [
        parser.get_doctest(block, {}, f"{page.name}[pycon {k}]", str(page), 0)
        for k, (_, _, block) in enumerate(_blocks(text, "pycon"))
    ]


def _pycon_regenerated(block: str) -> str:
    """The block with each example's output replaced by what it prints now."""
    import sys

    namespace: dict = {}
    out = []
    for ex in doctest.DocTestParser().get_examples(block):
        src_lines = ex.source.rstrip("\n").split("\n")
        out.append(">>> " + src_lines[0] + "\n")
        out.extend("... " + s + "\n" for s in src_lines[1:])
        buf = io.StringIO()
        old = sys.stdout
        sys.stdout = buf
        try:
            exec(compile(ex.source, "<pycon>", "single"), namespace)
        finally:
            sys.stdout = old
        out.append(buf.getvalue())
    return "".join(out)


def regenerate(page: Path, work: Path) -> bool:
    """Rewrite ``page``'s console and pycon outputs with today's; True when something changed."""
    text = page.read_text(encoding="utf-8")
    new = text
    for lang in ("console", "pycon"):
        for start, end, block in reversed(_blocks(new, lang)):
            if lang == "console":
                parts = []
                for command, shown in _split_console(block):
                    _, o, e = run_command(command, work)
                    parts.append(
                        f"$ {_wrap(command)}\n{shown if normalise(shown) == normalise(o + e) else o + e}"
                    )
                body = "".join(parts)
            else:
                body = _pycon_regenerated(block)
                body = block if normalise(body) == normalise(block) else body
            new = new[:start] + body + new[end:]
    if new != text:
        page.write_text(new, encoding="utf-8")
    return new != text


def _wrap(command: str, width: int = 110) -> str:
    """A long command broken into ``\\``-continued lines of at most ``width`` characters."""
    words, lines, cur = command.split(), [], ""
    for w in words:
        if cur and len(cur) + 1 + len(w) > width - 2:
            lines.append(cur)
            cur = "    " + w
        else:
            cur = f"{cur} {w}" if cur else w
    lines.append(cur)
    return " \\\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.docs_outputs", description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="rewrite the outputs shown in the pages")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        work = make_workspace(Path(tmp))
        for page in PAGES:
            text = page.read_text(encoding="utf-8")
            for c in sh_commands(text):  # the commands the shown outputs may depend on (files they write)
                if c.startswith(("bcaco plan", "bcaco demo")) and "recording/" not in c:
                    run_command(c, work)
            if args.write and regenerate(page, work):
                print(f"rewrote {page.relative_to(PROJECT_ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
