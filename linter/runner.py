"""Files -> findings (and fixed files), one file at a time, in parallel across cores.

The flow of one file: bytes -> prefilter (no rule's trigger in the bytes: no parse) -> parse ->
rules -> suppressions; with fixes: non-overlapping edits applied, re-parsed (a fix that adds a
syntax error is dropped and reported), repeated until nothing changes, written atomically.
Every failure is a message for that file; the run goes on.
"""

from __future__ import annotations

import gc
import itertools
import os
import re
from dataclasses import dataclass, field, replace
from functools import lru_cache, partial
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Iterator, Sequence

from tree_sitter import Tree

from . import suppress
from .cache import Cache, CachedAnalysis, Index, Record, Signature, content_digest, signature
from .config import DEFAULT_MAX_FILE_SIZE
from .fixes import Fix, WriteError, apply_edits, choose, write_atomically
from .headers import decide_by_includers
from .languages import LANGUAGES, UNDECIDED, Language, language_of
from .prefilter import Prefilter, _canonical
from .rule import FileContext, Finding, LineIndex, Rule, arbitrate
from .summaries import Summary, configured, merge, might_define, summary_aliases
from .syntax import PURE, error_count

if TYPE_CHECKING:
    from multiprocessing.context import BaseContext

MAX_PASSES = 10
_SUPPRESSION_MARK = b"notrig:"


@dataclass(frozen=True)
class CheckOptions:
    enabled: frozenset[str]
    fix: bool = False
    unsafe_fixes: bool = False
    write: bool = True  # False for --diff: compute fixes, write nothing
    max_file_size: int = DEFAULT_MAX_FILE_SIZE
    rule_options: tuple[tuple[str, object], ...] = ()  # from the configuration, sorted


@dataclass
class FileResult:
    path: str
    findings: list[Finding] = field(default_factory=list)
    fixed: dict[str, int] = field(default_factory=dict)  # code -> fixes applied
    source: bytes = b""  # the (fixed) text the findings refer to; b"" when none and nothing was fixed
    original: bytes | None = None  # `source` before the fixes (same encoding), set when they changed it
    warnings: list[str] = field(default_factory=list)
    error: str | None = None  # the file could not be read or written
    unsafe_fixes: bool = False  # whether unsafe fixes were on for this file (its config may say)
    # What the file's own functions and macros compute, as records (linter/summaries.py).
    summaries: list[tuple[str, str, int, str, str, str, str]] = field(default_factory=list)
    # Whether its check parsed it for its rules (the prefilter let it through, or a suppression
    # comment); None when it was not checked here (a cache hit).
    parsed: bool | None = field(default=None, compare=False, repr=False)
    # What the run's summaries could change in its check (Analysis.asked, .wanted, .language);
    # asked is None when unknown (a cache hit, a fix, a check that stopped early).
    asked: frozenset[str] | None = field(default=None, compare=False, repr=False)
    wanted: frozenset[frozenset[str | None]] = field(default=frozenset(), compare=False, repr=False)
    language: str = field(default="", compare=False, repr=False)
    # The reference header (`reference-path`) that this file's fixes include and --fix wrote,
    # or with --diff would write, because it was missing.
    created: list[str] = field(default_factory=list)
    # For the cache's index (see cache.Record): what the next run may know about the file
    # without reading it; None when there is nothing to record.
    cache_record: Record | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Encoding:
    """How the file's bytes map to the UTF-8 the parser reads (identity for UTF-8 and bytes)."""

    codec: str | None = None  # "utf-16-le" / "utf-16-be"; None: parse the bytes as they are
    bom: bytes = b""
    # Lines end in a lone "\r" (classic Mac OS): the grammars and the line index know only "\n",
    # so the text is read with "\n" (same length: every offset stays) and written back with "\r".
    cr_only: bool = False

    def decode(self, raw: bytes) -> bytes:
        work = raw if self.codec is None else raw[len(self.bom):].decode(self.codec).encode("utf-8")
        return work.replace(b"\r", b"\n") if self.cr_only else work

    def encode(self, work: bytes) -> bytes:
        if self.cr_only:
            work = work.replace(b"\n", b"\r")
        if self.codec is None:
            return work
        return self.bom + work.decode("utf-8").encode(self.codec)


def detect_encoding(raw: bytes) -> Encoding:
    for bom, codec in ((b"\xff\xfe", "utf-16-le"), (b"\xfe\xff", "utf-16-be")):
        if raw.startswith(bom):
            text = raw[len(bom):].decode(codec, "replace")
            return Encoding(codec, bom, "\r" in text and "\n" not in text)
    return Encoding(cr_only=b"\r" in raw and b"\n" not in raw)


def _rules() -> tuple[Rule, ...]:
    from notrig.rules import RULES

    return RULES


def known_rule_options() -> dict[str, type]:
    """Every configuration key some rule reads, with its type."""
    from .summaries import FunctionsOption

    known: dict[str, type] = {"functions": FunctionsOption}  # the engine's own: linter/summaries.py
    for rule in _rules():
        for name, (kind, _default) in rule.options.items():
            assert known.setdefault(name, kind) is kind, f"{rule.code}: option {name} declared twice with two types"
    return known


def _unused_rule() -> Rule:
    from notrig.rules import BY_CODE, UNUSED_SUPPRESSION

    return BY_CODE[UNUSED_SUPPRESSION]


def prefilter(enabled: frozenset[str]) -> Prefilter:
    """What a file must call for any enabled rule to fire (NT900 is gated by the suppression
    mark instead: it reports comments, not calls)."""
    return _prefilter(_rules(), _unused_rule().code, enabled)


@lru_cache(maxsize=64)
def _prefilter(rules: tuple[Rule, ...], unused: str, enabled: frozenset[str]) -> Prefilter:
    # Keyed by the rules too: a test that swaps the registry must not get the old rules back.
    return Prefilter([rule for rule in rules if rule.code in enabled and rule.code != unused])


@dataclass
class Analysis:
    findings: list[Finding]
    tree: Tree | None
    internal_errors: list[str]  # a rule crashed: its findings for this file are missing
    skipped: list[str] = field(default_factory=list)  # a rule gave up on input too deep for it
    # What the file's own functions and macros compute (linter/summaries.py), for the run.
    summaries: list[Summary] = field(default_factory=list)
    # What the run's summaries could change (FileContext.asked, .wanted) and the language the
    # file was read as; None when the rules did not read it.
    asked: frozenset[str] | None = None
    wanted: frozenset[frozenset[str | None]] = frozenset()
    language: str = ""


def analyze(src: bytes, language: Language, enabled: frozenset[str], path: str = "",
            tree: Tree | None = None, rule_options: tuple[tuple[str, object], ...] = ()) -> Analysis:
    """Every finding in `src`, suppressions applied; `tree`, when given, is `src` parsed."""
    file_codes = suppress.file_level_codes(src) if _SUPPRESSION_MARK in src else None
    if file_codes == ():
        return Analysis([], None, [])
    if file_codes:
        enabled = frozenset(c for c in enabled if not any(c.startswith(s) for s in file_codes))
    unused = _unused_rule()
    given = given_summaries(rule_options)
    active = prefilter(enabled).active(src, summary_aliases(given) if given else None)
    check_unused = unused.code in enabled and _SUPPRESSION_MARK in src
    if not active and not check_unused:
        if might_define(src) and prefilter(enabled).rules:
            # Nothing to report, but maybe a wrapper the other files of the run call.
            tree = language.parser().parse(src) if tree is None else tree
            ctx = FileContext(language, src, tree, rule_options, path, given)
            return Analysis([], None, [], summaries=exported(ctx, path))
        return Analysis([], None, [])
    if tree is None:
        tree = language.parser().parse(src)
    ctx = FileContext(language, src, tree, rule_options, path, given)
    findings: list[Finding] = []
    errors: list[str] = []
    skipped: list[str] = []
    for rule in active:
        try:
            findings.extend(rule.check(ctx))
        except RecursionError:
            skipped.append(f"{path}: {rule.code} skipped: expression nested too deeply")
        except Exception as exc:  # a bug in one rule must not end the run
            errors.append(f"{path}: internal error in {rule.code}: {type(exc).__name__}: {exc}")
    findings = arbitrate(findings, active)
    findings.sort(key=lambda f: (f.start, f.code))
    if _SUPPRESSION_MARK in src:
        lines = ctx.lines
        suppressions = suppress.find_suppressions(language, tree.root_node, lines)
        findings = suppress.apply(findings, suppressions)
        if check_unused:
            findings.extend(suppress.unused(suppressions, enabled, src, lines, unused.code, unused.name))
            findings.sort(key=lambda f: (f.start, f.code))
    summaries = exported(ctx, path) if might_define(src) else []
    return Analysis(findings, tree, errors, skipped, summaries, frozenset(ctx.asked), frozenset(ctx.wanted),
                    language.name)


RUN_SUMMARIES = "__summaries"  # the rule option that carries the run's summaries a file calls


def given_summaries(rule_options: tuple[tuple[str, object], ...]) -> list[Summary]:
    """The run's summaries a file calls, and the functions the configuration names."""
    out: list[Summary] = []
    for key, value in rule_options:
        if key == RUN_SUMMARIES and isinstance(value, tuple):
            out += [Summary.from_record(r) for r in value]
        elif key == "functions" and isinstance(value, (tuple, dict)):
            out += configured(value)
    return out


def exported(ctx: FileContext, path: str) -> list[Summary]:
    """The summaries of what `ctx`'s own file defines."""
    mark = f"{path}:"
    try:
        return sorted((s for s in ctx.summaries.values() if s.origin.startswith(mark)), key=lambda s: s.name)
    except RecursionError:
        return []


def _fix_key(finding: Finding) -> tuple[object, ...]:
    fix = finding.fix
    assert fix is not None
    return (finding.code, finding.message, tuple(e.content for e in fix.edits))


def fix_source(src: bytes, language: Language, options: CheckOptions, path: str,
               result: FileResult) -> tuple[bytes, Analysis]:
    """Apply fixes pass after pass until nothing changes; the final source and its analysis."""
    dropped: set[tuple[object, ...]] = set()
    analysis = analyze(src, language, options.enabled, path, rule_options=options.rule_options)
    for _ in range(MAX_PASSES):
        candidates = [f for f in analysis.findings if f.fix is not None and _fix_key(f) not in dropped]
        by_fix: dict[int, Finding] = {id(f.fix): f for f in candidates}
        taken, edits = choose((f.fix for f in candidates if f.fix is not None), options.unsafe_fixes)
        if not edits:
            break
        new = apply_edits(src, edits)
        before = error_count(analysis.tree.root_node) if analysis.tree is not None else 0
        analysis.tree = None  # only its error count was still needed: free it before the next parse
        _release_big(src)
        new_tree: Tree | None
        new_tree = language.parser().parse(new)
        if error_count(new_tree.root_node) > before:
            new_tree = None  # the text that goes on is another one
            taken, new = _without_breaking_fixes(src, taken, by_fix, before, language, options, result, dropped)
            if not taken:
                break
        for fix in taken:
            code = by_fix[id(fix)].code
            result.fixed[code] = result.fixed.get(code, 0) + 1
        src = new
        # Reuse the tree of the check above: a parse of a big file costs tens of bytes per
        # byte, and two at once double the peak.
        analysis = analyze(src, language, options.enabled, path, tree=new_tree, rule_options=options.rule_options)
        del new_tree
    else:
        # The cap was reached; converging on the last allowed pass is no failure.
        pending = [f.fix for f in analysis.findings if f.fix is not None and _fix_key(f) not in dropped]
        if choose(pending, options.unsafe_fixes)[1]:
            result.warnings.append(f"{path}: fixes still changing the file after {MAX_PASSES} passes; stopped")
    return src, analysis


# The dataflow facts of a file hold reference cycles, so its tree (tens of bytes per source byte,
# in C) is freed only when the cyclic collector runs, which may be many files later. Above this
# size, collect at once; below it a collection costs more than the memory is worth.
_COLLECT_ABOVE = 1 << 20


def _release_big(src: bytes) -> None:
    if len(src) > _COLLECT_ABOVE:
        gc.collect()


def _without_breaking_fixes(src: bytes, taken: list[Fix], by_fix: dict[int, Finding], before: int,
                            language: Language, options: CheckOptions, result: FileResult,
                            dropped: set[tuple[object, ...]]) -> tuple[list[Fix], bytes]:
    """Keep the fixes that, applied one by one, add no syntax error; report the others."""
    good: list[Fix] = []
    new = src
    lines = LineIndex(src)
    for fix in taken:
        trial, edits = choose([*good, fix], options.unsafe_fixes)
        candidate = apply_edits(src, edits)
        if error_count(language.parser().parse(candidate).root_node) > before:
            finding = by_fix[id(fix)]
            dropped.add(_fix_key(finding))
            loc = lines.location(finding.start)
            result.warnings.append(
                f"{result.path}:{loc.row}:{loc.column}: fix for {finding.code} dropped: it would add a syntax error")
            continue
        good, new = trial, candidate
    return good, new


def check_file(path: str, language_name: str, options: CheckOptions, cache: Cache | None = None) -> FileResult:
    """Read, check and (with options.fix) fix one file. Never raises for a bad file.

    With a cache, a file whose bytes were checked before under the same rules is not checked
    again, except under --fix when that check found something (there is something to fix)."""
    result = FileResult(path, unsafe_fixes=options.unsafe_fixes)
    status = _stat(path) if cache is not None else None  # before the read: see cache.Index
    raw = _read(path, options, result)
    if raw is None:
        return result
    if cache is None:
        _check_bytes(raw, language_name, options, result)
        return result
    content = content_digest(raw)
    key, hit = _lookup(cache, path, language_name, options, content)
    if hit is not None:
        _remember(result, status, content, key, hit, cache.selection(language_name, options.enabled,
                                                                     options.rule_options))
        return _restored(result, hit, raw)
    internal_errors = _check_bytes(raw, language_name, options, result)
    if _cacheable(result, options, internal_errors):
        analysis = CachedAnalysis(result.findings, result.warnings, result.summaries)
        cache.store(key.hex(), analysis)
        if result.original is None:  # a file --fix rewrote has another stat now
            _remember(result, status, content, key, analysis,
                      cache.selection(language_name, options.enabled, options.rule_options))
    return result


def _stat(path: str) -> Signature | None:
    try:
        return signature(os.stat(path))
    except OSError:
        return None  # _read reports it


def _remember(result: FileResult, status: Signature | None, content: bytes, key: bytes,
              analysis: CachedAnalysis, selection: bytes) -> None:
    if status is not None:
        result.cache_record = (status, content, key if analysis.clean else b"", selection)


def _lookup(cache: Cache, path: str, language_name: str, options: CheckOptions,
            content: bytes) -> tuple[bytes, CachedAnalysis | None]:
    """The file's key, and its entry when it can stand for checking the file now."""
    key = cache.key_of(path, language_name, options.enabled, content, options.rule_options)
    return key, _usable(cache.load(key.hex()), options)


def _usable(hit: CachedAnalysis | None, options: CheckOptions) -> CachedAnalysis | None:
    if hit is not None and options.fix and hit.findings:
        return None  # there is something to fix, which the cache cannot do
    return hit


def _read(path: str, options: CheckOptions, result: FileResult) -> bytes | None:
    """The file's bytes, or None (with a warning or error in `result`) when it is not checked."""
    try:
        with open(path, "rb") as handle:  # not pathlib: its objects cost more than the read
            # At most one byte over the limit, and no stat beforehand: a stat per file costs a
            # warm cached run a tenth of its time, and only an oversized file needs its size.
            raw = handle.read(options.max_file_size + 1)
            if len(raw) <= options.max_file_size:
                return raw
            size = os.fstat(handle.fileno()).st_size
        result.warnings.append(
            f"{path}: skipped: {size / 2**20:.1f} MiB is over the maximum file size "
            f"({options.max_file_size / 2**20:.1f} MiB, --max-file-size)")
        return None
    except OSError as exc:
        result.error = f"{path}: cannot read: {exc.strerror or exc}"
        return None


def _check_bytes(raw: bytes, language_name: str, options: CheckOptions, result: FileResult) -> list[str]:
    """Check (and fix) the file's bytes into `result`; the rules' internal errors.

    An undecided header's language is read from the bytes here, once the prefilter says they
    are parsed: a header without a trig call costs no sniff. (The cache keys it by the task's
    language, "h", and its bytes, which decide the language.)"""
    path = result.path
    encoding = detect_encoding(raw)
    if encoding.codec is None and b"\x00" in raw[:8192]:
        result.warnings.append(f"{path}: skipped: binary file (NUL bytes)")
        return []
    try:
        src = encoding.decode(raw)
    except UnicodeDecodeError:
        result.warnings.append(f"{path}: skipped: not valid {encoding.codec}")
        return []
    given = given_summaries(options.rule_options)
    result.parsed = True
    if not prefilter(options.enabled).wanted(src, summary_aliases(given) if given else None) and \
            _SUPPRESSION_MARK not in src:
        result.parsed = False
        if might_define(src) and prefilter(options.enabled).rules:  # a wrapper the run's other files may call
            result.summaries = _summaries_of(src, LANGUAGES[language_of(language_name, src)], options, path)
        return []
    language = LANGUAGES[language_of(language_name, src)]
    try:
        src.decode("utf-8")
    except UnicodeDecodeError:
        result.warnings.append(f"{path}: not valid UTF-8; checked as bytes, which fixes keep as they are")
    try:
        if options.fix:
            new, analysis = fix_source(src, language, options, path, result)
            if new != src:
                result.original = src  # what --diff compares: UTF-8 for a UTF-16 file too
                if options.write:
                    write_atomically(Path(path), raw, encoding.encode(new))
                _write_reference(path, src, new, options, result)
            src = new
        else:
            analysis = analyze(src, language, options.enabled, path, rule_options=options.rule_options)
    except WriteError as exc:
        result.error = f"{path}: {exc}"
        result.fixed.clear()
        analysis = analyze(src, language, options.enabled, path, rule_options=options.rule_options)
    except RecursionError:
        result.error = f"{path}: internal error: nesting too deep to check"
        return []
    except Exception as exc:  # a bug in notrig must cost this file, not the whole run
        result.error = f"{path}: internal error: {type(exc).__name__}: {exc}"
        result.fixed.clear()
        return [result.error]
    result.findings = analysis.findings
    result.summaries = [x.as_record() for x in analysis.summaries]
    if not options.fix and not analysis.internal_errors:
        result.asked, result.wanted, result.language = analysis.asked, analysis.wanted, analysis.language
    result.warnings.extend(analysis.skipped)
    if analysis.internal_errors:
        # An error, not a warning: the file's report is incomplete, so the run must not pass.
        messages = [result.error] if result.error else []
        messages += analysis.internal_errors
        result.error = "; ".join([messages[0]] + [m.removeprefix(f"{path}: ") for m in messages[1:]])
    if analysis.findings or result.original is not None:
        # Only a report of findings or a diff reads the text: a parsed file found quiet sends
        # none back from its worker, and its cache entry then needs no read to restore it.
        result.source = src
    return analysis.internal_errors


def _write_reference(path: str, original: bytes, new: bytes, options: CheckOptions, result: FileResult) -> None:
    """Write the reference header the fixes include where `reference-path` says, when missing
    (another file's fixes may have written it meanwhile: then it is left as it is)."""
    from .edits import reference_files

    for target, content in reference_files(path, original, new, options.rule_options):
        if not options.write:
            result.created.append(target)
            continue
        try:
            os.makedirs(os.path.dirname(target), exist_ok=True)
            with open(target, "xb") as handle:
                handle.write(content)
        except FileExistsError:
            continue
        except OSError as exc:
            result.warnings.append(f"{target}: cannot write the reference header the fixes of {path} include: "
                                   f"{exc.strerror or exc}")
            continue
        result.created.append(target)


def _summaries_of(src: bytes, language: Language, options: CheckOptions, path: str) -> list[tuple[str, str, int, str, str, str, str]]:
    try:
        tree = language.parser().parse(src)
        ctx = FileContext(language, src, tree, options.rule_options, path, given_summaries(options.rule_options))
        return [x.as_record() for x in exported(ctx, path)]
    except Exception:  # a bug here must not cost the run: the file's wrappers stay unknown
        return []


def _cacheable(result: FileResult, options: CheckOptions, internal_errors: list[str]) -> bool:
    """Whether `result` is what checking the bytes as read gives, every time.

    Not an error (a failed write, nesting too deep for this process's stack) nor a rule's
    internal error; under --fix only a file found clean, which a check would find clean too."""
    if result.error is not None or internal_errors:
        return False
    if options.fix:
        return not result.findings and not result.fixed and result.original is None
    return True


def _restored(result: FileResult, hit: CachedAnalysis, raw: bytes) -> FileResult:
    result.findings = list(hit.findings)
    result.warnings = list(hit.warnings)
    result.summaries = list(hit.summaries)
    if hit.findings:  # only a result with findings carries the file's text (see _check_bytes)
        result.source = detect_encoding(raw).decode(raw)
    return result


def _check_task(task: tuple[str, str, CheckOptions], cache: Cache | None = None) -> FileResult:
    result = check_file(*task, cache=cache)
    _release_big(result.source)  # before the worker reads its next file
    return result


def cached_result(path: str, language_name: str, options: CheckOptions, cache: Cache,
                  index: Index) -> FileResult | None:
    """The file's result from the cache, or None when it has to be checked.

    A file the index knows unchanged is not read, unless its entry holds what a report needs
    its text for; a clean one costs one stat."""
    try:
        status = os.stat(path)
    except OSError:
        return None  # let check_file report it, as it does without a cache
    if status.st_size > options.max_file_size:
        return None  # check_file says it is skipped
    known = index.known(path, status)
    if known is None:
        return _read_and_look_up(path, language_name, options, cache, signature(status))
    recorded, content, quiet, selection = known
    current = cache.selection(language_name, options.enabled, options.rule_options)
    hit: CachedAnalysis | None
    if quiet and selection == current:
        key = quiet  # the same bytes under the same selection: the same key, unhashed
        hit = CachedAnalysis()
    else:
        key = cache.key_of(path, language_name, options.enabled, content, options.rule_options)
        hit = CachedAnalysis() if key == quiet else _usable(cache.load(key.hex()), options)
        if hit is None:
            return None
    result = FileResult(path, unsafe_fixes=options.unsafe_fixes)
    _remember(result, recorded, content, key, hit, current)
    if not hit.findings:
        return _restored(result, hit, b"")
    raw = _read(path, options, FileResult(path))
    # The result's text must be the bytes the entry was made from: a file changed since its
    # stat (which moves its ctime) is checked again.
    return None if raw is None or _stat(path) != recorded else _restored(result, hit, raw)


def _read_and_look_up(path: str, language_name: str, options: CheckOptions, cache: Cache,
                      status: Signature) -> FileResult | None:
    result = FileResult(path, unsafe_fixes=options.unsafe_fixes)
    raw = _read(path, options, result)
    if raw is None:
        return None
    content = content_digest(raw)
    key, hit = _lookup(cache, path, language_name, options, content)
    if hit is None:
        return None
    _remember(result, status, content, key, hit, cache.selection(language_name, options.enabled, options.rule_options))
    return _restored(result, hit, raw)


_PROBE = 64  # files looked up before deciding that the cache is cold


def _serve_hits(tasks: Sequence[tuple[str, str, CheckOptions]], cache: Cache,
                index: Index) -> tuple[list[FileResult], Sequence[tuple[str, str, CheckOptions]]]:
    """The cache hits, served in this process, and the tasks left for the workers.

    When most of the first files miss, the cache is cold (a first run, a new selection): the
    lookups stop, and the workers look up the rest themselves rather than read every file twice."""
    hits: list[FileResult] = []
    misses: list[tuple[str, str, CheckOptions]] = []
    for number, task in enumerate(tasks):
        if number == _PROBE and len(misses) > _PROBE // 2:
            return hits, [*misses, *tasks[number:]]
        hit = cached_result(*task, cache, index)
        if hit is None:
            misses.append(task)
        else:
            hits.append(hit)
    return hits, misses


def run(tasks: Sequence[tuple[str, str, CheckOptions]], jobs: int, cache: Cache | None = None) -> Iterator[FileResult]:
    """Check files (`check`), then again those that call a function another file of the run
    defines and linter/summaries.py could read (a project's `my_acos`), now knowing what it
    computes."""
    tasks = decide_headers(tasks)
    results = list(check(tasks, jobs, cache))
    again = _callers_of_run_summaries(tasks, results)
    if not again:
        yield from results
        return
    redone = {r.path: r for r in check(again, jobs, cache)}
    for result in results:
        yield redone.get(result.path, result)


def decide_headers(tasks: Sequence[tuple[str, str, CheckOptions]]) -> Sequence[tuple[str, str, CheckOptions]]:
    """The tasks with each undecided header that a C source of the run includes made a C task
    (linter/headers.py); the others are left to their content. Reads only when the run has both."""
    decided = decide_by_includers(tasks, UNDECIDED, _read_for_includes)
    if not decided:
        return tasks
    return [(path, decided.get(path, language), options) for path, language, options in tasks]


def _read_for_includes(path: str) -> bytes | None:
    try:
        with open(path, "rb") as handle:
            return handle.read(DEFAULT_MAX_FILE_SIZE)
    except OSError:
        return None  # its check says why


_PURE_BYTES = frozenset(n.encode() for n in PURE)


def _callers_of_run_summaries(tasks: Sequence[tuple[str, str, CheckOptions]],
                              results: list[FileResult]) -> list[tuple[str, str, CheckOptions]]:
    """The tasks to check again with the summaries of the run's other files that they call."""
    table = merge(Summary.from_record(r) for result in results for r in result.summaries)
    if not table:
        return []
    by_path = {r.path: r for r in results}
    # A library's own definition of a standard name (Eigen's `numext::sin`) matters only where a
    # call spells its qualifier: an unqualified `sin(` is the language's (syntax.callee), and
    # re-checking every caller of `sin` would check most of a run twice.
    spelled: set[bytes] = set()
    read: set[bytes] = set()  # constants (summaries of arity 0: `#define M_HALFPI M_PI_2`) are read, not called
    for name, summary in table.items():
        parts = name.split("::")
        if summary.arity == 0:
            read.add(parts[-1].encode())
        elif parts[-1] in PURE:
            if len(parts) > 1:
                spelled.add("::".join(parts[-2:]).encode())
        else:
            spelled.add(parts[-1].encode())
    if not spelled and not read:
        return []
    # One regex per first word (`numext::` for every `numext::` name), led by its literal: a file
    # without the word costs one substring search, and no regex tries an alternation of every
    # name at every byte. The word boundary before a name is checked on the match.
    groups: dict[bytes, list[bytes]] = {}
    for word in spelled:
        head = word.split(b"::")[0] + b"::" if b"::" in word else word
        groups.setdefault(head, []).append(word[len(head):])
    scans = [(head, re.compile(rb"(" + re.escape(head) + rb"(?:" +
                               b"|".join(re.escape(r) for r in sorted(rests, key=len, reverse=True)) + rb"))\s*\("))
             for head, rests in sorted(groups.items())]
    # Constants are read, not called: a name of one on a line that computes trigonometry.
    constants = re.compile(rb"(" + b"|".join(re.escape(n) for n in sorted(read, key=len, reverse=True)) + rb")\b") \
        if read else None
    tails: dict[str, list[Summary]] = {}
    for name, summary in table.items():
        tails.setdefault(name.split("::")[-1], []).append(summary)
    # The run's names that can make a file parsed that was not: what the prefilter reads as a
    # needed call only through a summary (`pasin`, whose meaning calls asin; not `sin` itself,
    # nor `sinf`, whose own spelling is a needed name, which decides first: prefilter._canonical).
    # A file that holds none of them, and that its first check did not parse, would not be parsed
    # by a second one either: it keeps its first result (no finding), and is not read twice.
    aliases = summary_aliases(table.values())
    promoting: dict[int, tuple[bytes, ...]] = {}
    for _, _, options in tasks:
        if id(options) not in promoting:
            needed = prefilter(options.enabled).names
            promoting[id(options)] = tuple(sorted(
                key for key, means in aliases.items()
                if means & needed and not any(form in needed for form in _canonical(key))))
    again: list[tuple[str, str, CheckOptions]] = []
    with_summaries: dict[tuple[int, tuple[str, ...]], CheckOptions] = {}
    for path, language, options in tasks:
        result = by_path.get(path)
        if result is None or result.error is not None or (result.parsed is False and not promoting[id(options)]):
            continue
        try:
            with open(path, "rb") as handle:
                raw = handle.read(options.max_file_size + 1)
        except OSError:
            continue
        if result.parsed is False and not any(key in raw for key in promoting[id(options)]):
            continue  # (a cache hit does not say: the test below decides, after the names)
        own = {r[0] for r in result.summaries}
        called = {m.group(1).decode("utf-8", "surrogateescape").split("::")[-1]
                  for head, scan in scans if head in raw for m in scan.finditer(raw)
                  if _word_start(raw, m.start())} - own
        read_here = {m.group(1).decode("utf-8", "surrogateescape")
                     for m in (constants.finditer(raw) if constants is not None else ())
                     if _word_start(raw, m.start()) and _trig_line(raw, m.start())} - own
        called |= read_here
        if not called:
            continue
        names = tuple(sorted(called))
        key = (id(options), names)
        extended = with_summaries.get(key)
        if extended is None:
            records = tuple(s.as_record() for n in names for s in tails.get(n, ()))
            extended = with_summaries[key] = replace(
                options, rule_options=tuple(sorted((*options.rule_options, (RUN_SUMMARIES, records)),
                                                   key=lambda kv: kv[0])))
        # A constant of another file reaches a check through the constant evaluator, not through
        # a callee lookup that `asked` records: a file reading one is always checked again.
        if not _parsed_with(raw, extended) or (not read_here and _unchanged_by(raw, result, options, extended)):
            continue
        again.append((path, language, extended))
    return again


# A line that computes trigonometry: where a constant of another file (a name of π) may change
# a finding, so that a file only naming it elsewhere (a range check, a table) is not checked again.
_TRIG_WORD = re.compile(rb"(?i:(?:a|arc)?(?:sin|cos|tan)(?:h|2|f|l|pi)?)\s*\(")


def _trig_line(raw: bytes, at: int) -> bool:
    start = raw.rfind(b"\n", 0, at) + 1
    end = raw.find(b"\n", at)
    return _TRIG_WORD.search(raw, start, end if end >= 0 else len(raw)) is not None


def _word_start(raw: bytes, at: int) -> bool:
    """Whether a match at `at` starts a word (no letter, digit or `_` before it)."""
    return at == 0 or not (raw[at - 1:at].isalnum() or raw[at - 1:at] == b"_")


def _unchanged_by(raw: bytes, result: FileResult, options: CheckOptions, extended: CheckOptions) -> bool:
    """Whether checking the file again under `extended` (its options and the run's summaries of
    the names it calls) must give the result it has: the rules would run as they ran.

    The project's functions reach a check only through syntax.callee, which looks a callee up
    in them by its name as written (FileContext._resolve), and through the names FileContext.calls
    considers. As long as no answer differs, a second check asks the same questions in the same
    order (and its summaries come out as they did): an answer can differ only for a callee
    spelled as one of the summaries' names, which the first check did not look up (`asked`);
    and `calls` considers the summaries' own names only for a set of names their meaning is in,
    when the name's spelling alone would not (rule._tail_may_be). The prefilter's choice of
    rules must be the same too."""
    if result.asked is None or not result.language:
        return False
    records = [Summary.from_record(r) for key, value in extended.rule_options if key == RUN_SUMMARIES
               and isinstance(value, tuple) for r in value]
    if any(s.name in result.asked for s in records):
        return False
    from .rule import _tail_may_be

    dialect = LANGUAGES[result.language].dialect
    for s in records:
        entry, tail = s.entry(), s.name.split("::")[-1]
        for wanted in result.wanted:
            if (entry.head in wanted or entry.means in wanted or (None in wanted and entry.head is None)) and \
                    not _tail_may_be(tail, dialect, wanted):
                return False
    try:
        src = detect_encoding(raw).decode(raw)
    except UnicodeDecodeError:
        return False
    before, after = given_summaries(options.rule_options), given_summaries(extended.rule_options)
    chosen = prefilter(options.enabled)
    return chosen.active(src, summary_aliases(before) if before else None) == \
        chosen.active(src, summary_aliases(after) if after else None)


def _parsed_with(raw: bytes, options: CheckOptions) -> bool:
    """Whether a check of `raw` under `options` parses the file for its rules (what _check_bytes
    decides first). A file it does not parse gets no finding, with the run's summaries or
    without them: checking it again would only redo its own summaries, which no file reads
    after this second round. A file that cannot be decoded here is checked again, as before."""
    encoding = detect_encoding(raw)
    try:
        src = encoding.decode(raw)
    except UnicodeDecodeError:
        return True
    if _SUPPRESSION_MARK in src:
        return True
    given = given_summaries(options.rule_options)
    return prefilter(options.enabled).wanted(src, summary_aliases(given) if given else None)


def check(tasks: Sequence[tuple[str, str, CheckOptions]], jobs: int, cache: Cache | None = None) -> Iterator[FileResult]:
    """Check files, in parallel when there are enough of them to pay for the workers.

    Cache hits are served here, before any worker starts: a hit costs a stat (a read and a hash
    when the index does not know the file), less than sending the task to a worker and its
    result back. What the results teach the index is saved once they are all in."""
    if cache is None:
        yield from _checked(tasks, jobs, None)
        return
    index = cache.index()
    hits, tasks = _serve_hits(tasks, cache, index)
    for result in itertools.chain(hits, _checked(tasks, jobs, cache)):
        if result.cache_record is not None:
            index.learn(result.path, result.cache_record)
        yield result
    index.save()


def _checked(tasks: Sequence[tuple[str, str, CheckOptions]], jobs: int, cache: Cache | None) -> Iterator[FileResult]:
    if jobs <= 1 or len(tasks) < 8:
        for task in tasks:
            yield _check_task(task, cache)
        return
    # Imported here: a run of a few files, or of cache hits only, starts no worker.
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    context = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None
    done = 0
    try:
        with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
            chunk = max(1, min(64, len(tasks) // (jobs * 8)))
            for result in pool.map(partial(_check_task, cache=cache), tasks, chunksize=chunk):
                yield result
                done += 1
    except BrokenProcessPool:
        # A worker died (a crash in native code, or killed for memory). Check the files not yet
        # reported each in a process of its own: the one that kills it is named, the rest go on.
        for task in tasks[done:]:
            yield _isolated(task, context, cache)


def _isolated(task: tuple[str, str, CheckOptions], context: BaseContext | None, cache: Cache | None) -> FileResult:
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    try:
        with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
            return pool.submit(_check_task, task, cache).result()
    except BrokenProcessPool:
        return FileResult(task[0], error=f"{task[0]}: internal error: the process checking it died")


def iter_results(results: Iterable[FileResult]) -> list[FileResult]:
    return sorted(results, key=lambda r: r.path)
