"""Which lines changed since a git revision: what `--diff-base` limits the report to.

As reviewdog and diff-cover do, "changed" means the lines a `git diff --unified=0 REV` adds or
modifies in the working tree (staged or not), plus every line of untracked files that git does
not ignore: a pull request's new file is all new. A deleted line is not reported on; a renamed
file reports only what the rename changed.
"""

from __future__ import annotations

import re
import subprocess
from dataclasses import dataclass
from pathlib import Path


class GitError(Exception):
    pass


def _git(args: list[str], cwd: Path) -> str:
    try:
        proc = subprocess.run(["git", "-c", "core.quotePath=false", *args], cwd=cwd, capture_output=True,
                              text=True, encoding="utf-8", errors="surrogateescape")
    except FileNotFoundError as exc:
        raise GitError("--diff-base needs git, which is not on PATH") from exc
    if proc.returncode != 0:
        raise GitError(proc.stderr.strip() or f"git {args[0]} failed with status {proc.returncode}")
    return proc.stdout


@dataclass(frozen=True)
class Base:
    root: Path  # the work tree's top level, resolved
    commit: str


def resolve_base(rev: str, cwd: Path) -> Base:
    """The repository around `cwd` and the commit `rev` names; GitError with a clear message
    when `cwd` is not in a work tree or `rev` names no commit."""
    try:
        root = _git(["rev-parse", "--show-toplevel"], cwd).strip()
    except GitError as exc:
        raise GitError(f"--diff-base: {cwd} is not inside a git work tree ({exc})") from exc
    if not root:
        raise GitError(f"--diff-base: {cwd} is not inside a git work tree")
    try:
        commit = _git(["rev-parse", "--verify", "--quiet", "--end-of-options", f"{rev}^{{commit}}"], cwd).strip()
    except GitError:
        commit = ""
    if not commit:
        raise GitError(f"--diff-base: unknown revision {rev!r} (not a commit in {root})")
    return Base(Path(root).resolve(), commit)


_HUNK = re.compile(r"^@@ -\d+(?:,\d+)? \+(\d+)(?:,(\d+))? @@")
_ESCAPES = {"a": 7, "b": 8, "t": 9, "n": 10, "v": 11, "f": 12, "r": 13, '"': 34, "\\": 92}


def unquote(path: str) -> str:
    """A path as git prints it: C-quoted ("a\\tb", octal bytes) when it holds odd characters."""
    if not (path.startswith('"') and path.endswith('"')):
        return path
    out = bytearray()
    body = path[1:-1]
    i = 0
    while i < len(body):
        ch = body[i]
        if ch == "\\" and i + 1 < len(body):
            nxt = body[i + 1]
            if nxt in "01234567":
                out.append(int(body[i + 1:i + 4], 8))
                i += 4
                continue
            out.append(_ESCAPES.get(nxt, ord(nxt)))
            i += 2
            continue
        out.extend(ch.encode("utf-8", "surrogateescape"))
        i += 1
    return out.decode("utf-8", "surrogateescape")


def parse_diff(diff: str) -> dict[str, set[int]]:
    """Changed line numbers of the new side, per path (relative to the top level)."""
    changed: dict[str, set[int]] = {}
    current: set[int] | None = None
    for line in diff.splitlines():
        if line.startswith("+++ "):
            target = line[4:]
            # git may end the name with a tab when it holds a space (GNU diff's convention).
            target = unquote(target.rstrip("\t"))
            current = None if target == "/dev/null" else changed.setdefault(target.removeprefix("b/"), set())
            continue
        match = _HUNK.match(line)
        if match and current is not None:
            start, count = int(match.group(1)), int(match.group(2) or "1")
            current.update(range(start, start + count))
    return changed


@dataclass(frozen=True)
class ChangedLines:
    root: Path
    lines: dict[Path, frozenset[int] | None]  # resolved path -> changed rows; None: a new file

    def touches(self, path: str, first: int, last: int) -> bool:
        """Whether rows first..last of `path` include a changed line."""
        key = Path(path).resolve()
        if key not in self.lines:
            return False
        rows = self.lines[key]
        return rows is None or any(r in rows for r in range(first, last + 1))


def changed_lines(base: Base) -> ChangedLines:
    diff = _git(["diff", "--unified=0", "--no-color", "--no-ext-diff", "--no-textconv", "--find-renames",
                 "--src-prefix=a/", "--dst-prefix=b/", base.commit, "--"], base.root)
    lines: dict[Path, frozenset[int] | None] = {
        (base.root / rel).resolve(): frozenset(rows) for rel, rows in parse_diff(diff).items()}
    untracked = _git(["ls-files", "--others", "--exclude-standard", "-z"], base.root)
    for rel in filter(None, untracked.split("\0")):
        lines[(base.root / rel).resolve()] = None
    return ChangedLines(base.root, lines)
