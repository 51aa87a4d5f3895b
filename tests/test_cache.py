"""The result cache: the same output with and without it, a changed input is never served from
it, broken entries are misses, --fix still fixes, and two runs can share one directory.

The end-to-end tests run the installed `notrig` in a subprocess with `--cache-dir` in tmp_path;
the entry round trip runs in process over every fixture.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from notrig.linter.cache import CACHEDIR_TAG, Cache, CachedAnalysis, _decode, _encode, fingerprint
from notrig.linter.languages import LANGUAGES, language_for_path
from notrig.linter.runner import analyze
from notrig.rules import RULES
from tools import FIXTURES, notrig_command

SMELLY = (
    "#include <math.h>\n"
    "float f(float x){ return cosf(acosf(x)); }\n"
    "float g(float c){ float a = acosf(c); return sinf(a); }\n"
    "double k(double y, double x){ return sin(atan2(y, x)); }\n"
    "float u(float x){ return cosf(x); } // notrig: ignore[NT101]\n"
)
CLEAN = "#include <math.h>\nfloat f(float x){ return cosf(x); }\n"
DEFAULT = frozenset(r.code for r in RULES if r.default_enabled)


def notrig(*args: str, cwd: Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run([*notrig_command(), *args], capture_output=True, text=True, cwd=cwd, timeout=120,
                          env=env)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def entries(cache: Path) -> list[Path]:
    return sorted(p for p in cache.rglob("*") if p.is_file() and p.suffix in (".json", ".clean"))


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A small project: findings with fixes and a dead declaration, a suppression and an unused
    one, a clean file, a file no rule needs to parse, invalid UTF-8, UTF-16 and a binary file."""
    src = tmp_path / "src"
    src.mkdir()
    (src / "smelly.c").write_text(SMELLY)
    (src / "clean.c").write_text(CLEAN)
    (src / "plain.h").write_text("int add(int a, int b);\n")
    (src / "shader.frag").write_text("float f(float x){ return sin(acos(x)); } // notrig: ignore[NT104]\n")
    (src / "latin1.c").write_bytes(b"/* caf\xe9 */\nfloat f(float x){ return cosf(acosf(x)); }\n")
    (src / "wide.c").write_bytes(b"\xff\xfe" + "float f(float x){ return cosf(acosf(x)); }\n".encode("utf-16-le"))
    (src / "blob.c").write_bytes(b"acos\x00\x01\x02")
    return tmp_path


def run_json(tree: Path, *extra: str) -> tuple[int, str, str]:
    proc = notrig("check", "--output-format", "json", *extra, "src", cwd=tree)
    return proc.returncode, proc.stdout, proc.stderr


def test_output_is_the_same_with_a_cold_cache_a_warm_one_and_none(tree: Path) -> None:
    cache = tree / "cache"
    uncached = run_json(tree, "--no-cache")
    assert uncached[0] == 1 and json.loads(uncached[1]), uncached
    cold = run_json(tree, "--cache-dir", str(cache))
    written = entries(cache)
    warm = run_json(tree, "--cache-dir", str(cache))
    assert cold == uncached
    assert warm == uncached
    assert len(written) == 7  # one per file
    assert entries(cache) == written  # the warm run found them all
    text = notrig("check", "--no-cache", "src", cwd=tree)
    assert notrig("check", "--cache-dir", str(cache), "src", cwd=tree).stdout == text.stdout


def test_a_warm_run_reads_the_entries_instead_of_parsing(tree: Path) -> None:
    cache = tree / "cache"
    run_json(tree, "--cache-dir", str(cache))
    forged = 0
    for entry in entries(cache):
        if entry.suffix == ".json" and "is just `x`" in entry.read_text():
            entry.write_text(entry.read_text().replace("is just `x`", "came from the cache"))
            forged += 1
    assert forged == 3  # smelly.c, latin1.c, wide.c
    _, out, _ = run_json(tree, "--cache-dir", str(cache))
    assert "came from the cache" in out


def test_a_changed_file_or_selection_is_checked_again(tree: Path) -> None:
    cache = tree / "cache"
    run_json(tree, "--cache-dir", str(cache))
    before = set(entries(cache))
    (tree / "src" / "clean.c").write_text(CLEAN.replace("cosf(x)", "cosf(acosf(x))"))
    code, out, _ = run_json(tree, "--cache-dir", str(cache))
    assert sum(1 for f in json.loads(out) if f["filename"].endswith("clean.c")) == 1
    assert len(set(entries(cache)) - before) == 1  # only the changed file got a new entry
    narrowed = run_json(tree, "--cache-dir", str(cache), "--select", "NT103")
    assert narrowed == run_json(tree, "--no-cache", "--select", "NT103")
    assert {f["code"] for f in json.loads(narrowed[1])} == {"NT103"}


def test_a_changed_configuration_is_checked_again(tree: Path) -> None:
    cache = tree / "cache"
    run_json(tree, "--cache-dir", str(cache))
    (tree / "notrig.toml").write_text('[per-file-ignores]\n"src/smelly.c" = ["NT1"]\n')
    code, out, _ = run_json(tree, "--cache-dir", str(cache))
    assert not any(f["filename"].endswith("smelly.c") for f in json.loads(out))
    assert (code, out) == run_json(tree, "--no-cache")[:2]


@pytest.mark.parametrize("damage", [b"", b"{\"findings\": [[\"NT1", b"[1, 2]", b"\x00\xff garbage",
                                    b'{"findings": [[1, 2, 3, 4, 5, 6, 7, 8]], "warnings": []}',
                                    b'{"findings": [], "warnings": [7]}'],
                         ids=["empty", "torn", "other-shape", "garbage", "bad-finding", "bad-warning"])
def test_a_broken_entry_is_a_miss_and_is_rewritten(tree: Path, damage: bytes) -> None:
    cache = tree / "cache"
    expected = run_json(tree, "--no-cache")
    run_json(tree, "--cache-dir", str(cache))
    damaged = [p for p in entries(cache) if p.suffix == ".json"]
    assert damaged
    for entry in damaged:
        entry.write_bytes(damage)
    assert run_json(tree, "--cache-dir", str(cache)) == expected
    assert all(json.loads(p.read_bytes()) for p in damaged)  # rewritten whole


def test_fix_processes_a_file_whose_cached_check_found_something(tree: Path) -> None:
    cache = tree / "cache"
    run_json(tree, "--cache-dir", str(cache))  # caches the findings of smelly.c
    proc = notrig("check", "--fix", "--cache-dir", str(cache), "src/smelly.c", cwd=tree)
    assert "float f(float x){ return x; }" in (tree / "src" / "smelly.c").read_text()
    assert "1 fixed" in proc.stdout or "fixed" in proc.stdout, proc.stdout


def test_fix_on_a_cached_clean_tree_changes_nothing(tree: Path) -> None:
    cache = tree / "cache"
    (tree / "src" / "smelly.c").unlink()
    for name in ("latin1.c", "wide.c", "shader.frag"):
        (tree / "src" / name).unlink()
    run_json(tree, "--cache-dir", str(cache))
    before = {p: p.read_bytes() for p in (tree / "src").iterdir()}
    proc = notrig("check", "--fix", "--cache-dir", str(cache), "src", cwd=tree)
    assert proc.returncode == 0 and "All checks passed!" in proc.stdout, proc.stdout + proc.stderr
    assert {p: p.read_bytes() for p in (tree / "src").iterdir()} == before


def test_the_cache_lives_in_the_project_root_and_is_tagged(tree: Path) -> None:
    (tree / "notrig.toml").write_text("ignore = []\n")
    proc = notrig("check", "--exit-zero", ".", cwd=tree / "src")
    assert proc.returncode == 0, proc.stderr
    cache = tree / ".notrig_cache"
    assert (cache / "CACHEDIR.TAG").read_text() == CACHEDIR_TAG
    assert (cache / ".gitignore").read_text().splitlines()[-1] == "*"
    assert entries(cache)
    assert not (tree / "src" / ".notrig_cache").exists()


def test_no_cache_writes_nothing_and_the_environment_can_move_it(tree: Path) -> None:
    notrig("check", "--no-cache", "src", cwd=tree)
    assert not (tree / ".notrig_cache").exists()
    elsewhere = tree / "elsewhere"
    notrig("check", "src", cwd=tree, env={**os.environ, "NOTRIG_CACHE_DIR": str(elsewhere)})
    assert entries(elsewhere) and not (tree / ".notrig_cache").exists()


def test_a_cache_that_cannot_be_created_only_warns(tree: Path) -> None:
    (tree / "file").write_text("not a directory\n")
    expected = run_json(tree, "--no-cache")
    code, out, err = run_json(tree, "--cache-dir", str(tree / "file" / "cache"))
    assert (code, out) == expected[:2]
    assert "notrig: warning: cache disabled: cannot create" in err


def test_two_runs_can_share_one_cache(tree: Path) -> None:
    for i in range(40):  # enough files for both runs to be writing at the same time
        (tree / "src" / f"copy{i}.c").write_text(SMELLY if i % 2 else CLEAN)
    expected = run_json(tree, "--no-cache")
    cache = tree / "cache"
    args = [*notrig_command(), "check", "--output-format", "json", "--jobs", "2", "--cache-dir", str(cache), "src"]
    runs = [subprocess.Popen(args, cwd=tree, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for _ in range(3)]
    for proc in runs:
        out, err = proc.communicate(timeout=120)
        assert (proc.returncode, out, err) == expected
    assert not [p for p in cache.rglob("*.tmp")]  # no temporary file left behind
    assert run_json(tree, "--cache-dir", str(cache)) == expected


# --- in process -----------------------------------------------------------------------------------


def fixture_sources() -> list[Path]:
    return sorted(p for p in FIXTURES.rglob("*") if p.is_file() and language_for_path(p) is not None)


def test_entries_round_trip_every_fixture_finding() -> None:
    total = 0
    for path in fixture_sources():
        language = language_for_path(path)
        assert language is not None
        src = path.read_bytes() + b"\n/* \xff\xfe not UTF-8 */ float z(float q){ return cos(acos(q)); }\n"
        findings = analyze(src, LANGUAGES[language.name], DEFAULT | {"NT900"}, str(path)).findings
        analysis = CachedAnalysis(findings, [f"{path}: a warning \udcff"])
        assert _decode(json.loads(json.dumps(_encode(analysis)))) == analysis, path
        total += len(findings)
    assert total > 50  # the fixtures are full of findings with fixes


def test_the_key_covers_path_language_rules_and_bytes(tmp_path: Path) -> None:
    cache = Cache.open(tmp_path / "c")
    base = cache.key("a.c", "c", DEFAULT, b"cos(acos(x))")
    variants = [cache.key("b.c", "c", DEFAULT, b"cos(acos(x))"), cache.key("a.c", "cpp", DEFAULT, b"cos(acos(x))"),
                cache.key("a.c", "c", DEFAULT - {"NT101"}, b"cos(acos(x))"), cache.key("a.c", "c", DEFAULT, b"cos(acos(y))"),
                Cache(tmp_path / "c", "another engine").key("a.c", "c", DEFAULT, b"cos(acos(x))"),
                cache.key("a.c", "c", DEFAULT, b"cos(acos(x))", (("some-option", 3),))]
    assert len({base, *variants}) == 7
    assert cache.key("a.c", "c", frozenset(sorted(DEFAULT, reverse=True)), b"cos(acos(x))") == base


def test_the_engine_fingerprint_follows_the_rule_sources(tmp_path: Path) -> None:
    (tmp_path / "rules").mkdir()
    rule = tmp_path / "rules" / "one.py"
    rule.write_text("CODE = 'NT101'\n")
    before = fingerprint([tmp_path])
    assert fingerprint([tmp_path]) == before
    rule.write_text("CODE = 'NT102'\n")
    assert fingerprint([tmp_path]) != before


def test_the_engine_fingerprint_follows_the_data_the_rules_read(tmp_path: Path) -> None:
    """NT401's messages quote rules/studies/loops.json and fixes paste rules/reference/: a
    changed study or reference must not be hidden by results cached before it."""
    (tmp_path / "rules" / "studies").mkdir(parents=True)
    study = tmp_path / "rules" / "studies" / "loops.json"
    study.write_text('{"drift": 4.6}\n')
    (tmp_path / "rules" / "__pycache__").mkdir()
    before = fingerprint([tmp_path])
    (tmp_path / "rules" / "__pycache__" / "one.cpython-311.pyc").write_bytes(b"compiled")  # not an input
    assert fingerprint([tmp_path]) == before
    study.write_text('{"drift": 4.7}\n')
    assert fingerprint([tmp_path]) != before


def test_the_runner_gives_the_same_results_cold_warm_and_partly_warm(tmp_path: Path) -> None:
    from notrig.linter.runner import CheckOptions, run

    files = []
    for i in range(100):  # more than the runner probes before it calls a cache cold
        path = tmp_path / f"f{i:03d}.c"
        path.write_text(SMELLY if i % 3 == 0 else CLEAN)
        files.append(path)
    tasks = [(str(p), "c", CheckOptions(DEFAULT)) for p in files]

    def results(cache: Cache | None) -> list[object]:
        return sorted(run(tasks, 2, cache), key=lambda r: r.path)

    cache = Cache.open(tmp_path / "cache")
    assert results(cache) == results(None)  # cold: the workers look up and store
    assert len(entries(tmp_path / "cache")) == 100
    assert results(cache) == results(None)  # warm: every hit served before any worker
    for path in files[:80]:  # most of the probed files now miss: the rest go to the workers
        path.write_text(path.read_text() + "float h(float x) { return sinf(asinf(x)); }\n")
    assert results(cache) == results(None)
    assert len(entries(tmp_path / "cache")) == 180


# --- the index: unchanged files are neither read nor hashed ----------------------------------------


@pytest.fixture
def trusting(monkeypatch: pytest.MonkeyPatch) -> None:
    """Trust stats taken right after a write: the tests' files are all younger than RACY_NS."""
    import notrig.linter.cache as cache_module

    monkeypatch.setattr(cache_module, "RACY_NS", -10**18)


def run_in_process(tree: Path, cache: Cache, *names: str) -> dict[str, object]:
    from notrig.linter.runner import CheckOptions, run

    tasks = [(str(tree / "src" / name), "c", CheckOptions(DEFAULT)) for name in names]
    return {Path(r.path).name: (r.findings, r.warnings, r.error) for r in run(tasks, 1, cache)}


def uncached(tree: Path, *names: str) -> dict[str, object]:
    from notrig.linter.runner import CheckOptions, run

    tasks = [(str(tree / "src" / name), "c", CheckOptions(DEFAULT)) for name in names]
    return {Path(r.path).name: (r.findings, r.warnings, r.error) for r in run(tasks, 1, None)}


def test_a_warm_run_serves_an_indexed_file_without_reading_it(tree: Path, trusting: None) -> None:
    cache = Cache.open(tree / "cache")
    names = ("smelly.c", "clean.c", "plain.h")
    run_in_process(tree, cache, *names)
    assert set(cache.index()._here) == {str(tree / "src" / n) for n in names}
    # Swap plain.h's bytes for other ones behind the index's back, keeping its whole stat but
    # ctime (which no call can set): the ctime alone must give the change away.
    plain = tree / "src" / "plain.h"
    status = plain.stat()
    plain.write_text("float zz=cos(acos(q));\n")  # as long as "int add(int a, int b);\n"
    os.utime(plain, ns=(status.st_atime_ns, status.st_mtime_ns))
    assert (plain.stat().st_size, plain.stat().st_mtime_ns) == (status.st_size, status.st_mtime_ns)
    assert run_in_process(tree, cache, *names) == uncached(tree, *names)
    assert run_in_process(tree, cache, *names)["plain.h"][0]  # its new finding, from the index's run too


def test_an_indexed_quiet_file_is_checked_again_under_another_selection(tree: Path, trusting: None) -> None:
    """The index serves a quiet file unhashed only under the selection it was recorded under."""
    from notrig.linter.runner import CheckOptions, run

    cache = Cache.open(tree / "cache")
    smelly = str(tree / "src" / "smelly.c")
    [narrow] = run([(smelly, "c", CheckOptions(frozenset({"NT999"})))], 1, cache)  # no such rule: quiet
    assert narrow.findings == [] and cache.index()._here[smelly][2] != b""  # recorded quiet
    [wide] = run([(smelly, "c", CheckOptions(DEFAULT))], 1, cache)
    assert wide.findings and wide.findings == uncached(tree, "smelly.c")["smelly.c"][0]


def test_the_index_does_not_trust_a_file_changed_just_before_the_run(tree: Path) -> None:
    from notrig.linter.cache import Index, signature

    cache = Cache.open(tree / "cache")
    run_in_process(tree, cache, "smelly.c", "clean.c")
    assert cache.index()._here == {}  # both were written within RACY_NS of the run: not recorded
    index = Index(str(tree / "index"), {})
    old = tree / "src" / "clean.c"
    record = (signature(old.stat()), b"\0" * 32, b"", b"\0" * 8)
    index.learn(str(old), record)
    assert index.learned == {}
    index.started_ns = old.stat().st_ctime_ns + 3 * 10**9  # a run starting seconds after the change
    index.learn(str(old), record)
    assert index.learned == {str(old): record}


def test_a_deleted_file_a_new_file_and_a_changed_file(tree: Path, trusting: None) -> None:
    cache = Cache.open(tree / "cache")
    run_in_process(tree, cache, "smelly.c", "clean.c", "plain.h")
    (tree / "src" / "smelly.c").unlink()
    (tree / "src" / "new.c").write_text(SMELLY)
    (tree / "src" / "clean.c").write_text(CLEAN + "float g(float x){ return sinf(asinf(x)); }\n")
    names = ("smelly.c", "clean.c", "plain.h", "new.c")
    got = run_in_process(tree, cache, *names)
    assert got == uncached(tree, *names)
    assert got["smelly.c"][2] and got["new.c"][0] and got["clean.c"][0]  # gone, found, found
    assert str(tree / "src" / "new.c") in cache.index()._here


@pytest.mark.parametrize("damage", [b"", b"\x00\xff garbage", b"\xe3\x02\x00\x00\x00",
                                    __import__("marshal").dumps(("notrig index 2", {"x": {"a.c": 7}})),
                                    __import__("marshal").dumps(["not", "a", "pair"])],
                         ids=["empty", "garbage", "truncated", "bad-record", "other-shape"])
def test_a_broken_index_is_an_empty_one(tree: Path, trusting: None, damage: bytes) -> None:
    cache = Cache.open(tree / "cache")
    names = ("smelly.c", "clean.c", "plain.h")
    run_in_process(tree, cache, *names)
    index = Path(cache.index().path)
    assert index.is_file()
    index.write_bytes(damage)
    assert run_in_process(tree, cache, *names) == uncached(tree, *names)
    assert set(cache.index()._here) == {str(tree / "src" / n) for n in names}  # rewritten


def test_the_command_line_finds_a_change_the_index_cannot_see(tree: Path) -> None:
    """End to end, with the real racy window: a file changed keeping its size and mtime."""
    cache = tree / "cache"
    first = run_json(tree, "--cache-dir", str(cache))
    clean = tree / "src" / "clean.c"
    status = clean.stat()
    clean.write_text(CLEAN.replace("cosf(x)", "cosf(y)").replace("float x", "float y"))
    os.utime(clean, ns=(status.st_atime_ns, status.st_mtime_ns))
    assert clean.stat().st_size == status.st_size
    assert run_json(tree, "--cache-dir", str(cache)) == run_json(tree, "--no-cache") == first
    clean.write_text(CLEAN.replace("cosf(x)", "cosf(acosf(x))"))
    out = json.loads(run_json(tree, "--cache-dir", str(cache))[1])
    assert sum(1 for f in out if f["filename"].endswith("clean.c")) == 1
