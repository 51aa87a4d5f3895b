"""Discovery: walking, languages by extension, exclusions, .gitignore, links and duplicates."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from notrig.linter.config import ConfigError, SettingsResolver
from notrig.linter.files import DiscoveryError, SourceFile, discover

KNOWN = ("NT101", "NT102", "NT201")


@pytest.fixture(autouse=True)
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)


def tree(root: Path, *entries: str | dict[str, str]) -> None:
    """Creates each file named by a string (empty) or by a dict's keys (with its values)."""
    for entry in entries:
        for name, text in ({entry: ""} if isinstance(entry, str) else entry).items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_text(text)


def run(
    *paths: str, resolver: SettingsResolver | None = None, **options
) -> list[SourceFile | DiscoveryError]:
    return list(discover(list(paths) or ["."], resolver or SettingsResolver(KNOWN), **options))


def found(*paths: str, **options) -> list[str]:
    results = run(*paths, **options)
    assert all(isinstance(r, SourceFile) for r in results), results
    return [str(r.path) for r in results]


def errors(*paths: str, **options) -> list[tuple[str, str]]:
    return [
        (str(r.path), r.message) for r in run(*paths, **options) if isinstance(r, DiscoveryError)
    ]


# --- walking and languages -----------------------------------------------------------------------


def test_walk_finds_sources_sorted(tmp_path: Path) -> None:
    tree(
        tmp_path, "b.c", "a.cpp", "z/y.cu", "z/a.frag", "m/n.hlsl", "notes.txt", "Makefile", "x.py"
    )
    assert found() == ["a.cpp", "b.c", "m/n.hlsl", "z/a.frag", "z/y.cu"]


def test_languages(tmp_path: Path) -> None:
    tree(tmp_path, "a.c", "b.hpp", "c.cuh", "d.vert", "e.hlsli", "f.metal", "G.CPP")
    languages = {str(r.path): r.language for r in run()}
    assert languages == {
        "G.CPP": "cpp",
        "a.c": "c",
        "b.hpp": "cpp",
        "c.cuh": "cuda",
        "d.vert": "glsl",
        "e.hlsli": "hlsl",
        "f.metal": "metal",
    }


def test_paths_relative_to_cwd(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    tree(tmp_path, "proj/src/a.c", "other/b.c")
    monkeypatch.chdir(tmp_path / "proj")
    assert found(".") == ["src/a.c"]
    assert found("src") == ["src/a.c"]
    assert found("./src/") == ["src/a.c"]
    assert found("src/a.c") == ["src/a.c"]
    assert found(str(tmp_path / "proj" / "src")) == ["src/a.c"]
    assert found("../other") == [str(tmp_path / "other" / "b.c")]


def test_explicit_unknown_extension_is_skipped_silently(tmp_path: Path) -> None:
    tree(tmp_path, "README.md", "a.c")
    assert run("README.md") == []
    assert found("README.md", "a.c") == ["a.c"]


def test_nonexistent_path(tmp_path: Path) -> None:
    assert errors("missing.c", "gone/") == [
        ("missing.c", "No such file or directory"),
        ("gone", "No such file or directory"),
    ]


def test_extension_mapping_from_config(tmp_path: Path) -> None:
    tree(tmp_path, "fx/a.shader", "fx/b.C", "plain/c.shader")
    tree(tmp_path, {"fx/notrig.toml": "[extensions]\nshader = 'glsl'\n'.C' = 'c'\n"})
    results = {str(r.path): r.language for r in run()}
    # The mapping applies where that config does; `.C` is matched case-insensitively.
    assert results == {"fx/a.shader": "glsl", "fx/b.C": "c"}


def test_cli_extensions_win(tmp_path: Path) -> None:
    tree(tmp_path, "a.shader", "b.h")
    tree(tmp_path, {"notrig.toml": "[extensions]\nshader = 'glsl'\n"})
    results = {str(r.path): r.language for r in run(cli_extensions={"shader": "hlsl", ".h": "c"})}
    assert results == {"a.shader": "hlsl", "b.h": "c"}


def test_cli_extension_unknown_language() -> None:
    with pytest.raises(ConfigError, match="unknown language 'glls'"):
        run(cli_extensions={"shader": "glls"})


def test_source_file_carries_its_settings(tmp_path: Path) -> None:
    tree(tmp_path, "a.c", "sub/b.c")
    tree(tmp_path, {"notrig.toml": "select = ['NT1']\n"}, {"sub/notrig.toml": "select = ['NT2']\n"})
    settings = {str(r.path): r.settings.select for r in run()}
    assert settings == {"a.c": ("NT1",), "sub/b.c": ("NT2",)}
    assert [r.settings.root for r in run("sub/b.c")] == [tmp_path / "sub"]


def test_invalid_config_met_during_the_walk_is_an_error(tmp_path: Path) -> None:
    tree(tmp_path, "sub/a.c", {"sub/notrig.toml": "selekt = []\n"})
    with pytest.raises(ConfigError, match="unknown key 'selekt'"):
        run()


# --- exclusions ----------------------------------------------------------------------------------


def test_default_excludes_prune_walks(tmp_path: Path) -> None:
    tree(
        tmp_path,
        "a.c",
        "node_modules/x.c",
        "sub/.venv/y.c",
        "dist/z.c",
        ".git/hooks/h.c",
        "build/b.c",
    )
    assert found() == ["a.c", "build/b.c"]


def test_explicit_file_in_excluded_directory_is_checked(tmp_path: Path) -> None:
    tree(tmp_path, "node_modules/x.c", "gen/y.c", {"notrig.toml": "extend-exclude = ['gen']\n"})
    assert found("node_modules/x.c", "gen/y.c") == ["node_modules/x.c", "gen/y.c"]


def test_force_exclude_applies_to_explicit_paths(tmp_path: Path) -> None:
    tree(tmp_path, "node_modules/x.c", "gen/y.c", "src/gen.c", "src/ok.c", "lib/node_modules")
    tree(tmp_path, {"notrig.toml": "extend-exclude = ['gen/', '/src/gen.c']\n"})
    paths = ["node_modules/x.c", "gen/y.c", "src/gen.c", "src/ok.c", "gen", "node_modules"]
    assert found(*paths, force_exclude=True) == ["src/ok.c"]


def test_explicit_excluded_directory_is_walked(tmp_path: Path) -> None:
    tree(tmp_path, "dist/a.c", "dist/node_modules/b.c", "dist/sub/c.c")
    # Named on the command line, `dist` is walked; what lies below it is still pruned.
    assert found("dist") == ["dist/a.c", "dist/sub/c.c"]
    assert found("dist", force_exclude=True) == []


def test_exclude_replaces_defaults(tmp_path: Path) -> None:
    tree(
        tmp_path, "node_modules/x.c", "vendor/y.c", "a.c", {"notrig.toml": "exclude = ['vendor']\n"}
    )
    assert found() == ["a.c", "node_modules/x.c"]


def test_extend_exclude_is_relative_to_the_config(tmp_path: Path) -> None:
    tree(tmp_path, "proj/src/gen/a.c", "proj/src/b.c", "proj/gen/c.c", "proj/lib/src/gen/d.c")
    tree(tmp_path, {"proj/notrig.toml": "extend-exclude = ['src/gen', '*.gen.c']\n"})
    tree(tmp_path, "proj/x.gen.c", "proj/deep/y.gen.c")
    # Anchored to proj/ whatever the working directory; `*.gen.c` has no slash: anywhere.
    assert found("proj") == ["proj/gen/c.c", "proj/lib/src/gen/d.c", "proj/src/b.c"]
    assert found("proj/src") == ["proj/src/b.c"]


def test_nested_config_exclusions_take_over(tmp_path: Path) -> None:
    tree(
        tmp_path,
        "a/skip.c",
        "a/keep.c",
        "b/skip.c",
        {"notrig.toml": "extend-exclude = ['skip.c']\n"},
    )
    tree(
        tmp_path, {"b/notrig.toml": ""}
    )  # b/ has its own config: the outer exclusions do not apply
    assert found() == ["a/keep.c", "b/skip.c"]


def test_extra_exclude_is_relative_to_cwd(tmp_path: Path) -> None:
    tree(tmp_path, "src/a.c", "src/b.c", "tests/c.c")
    assert found(extra_exclude=["src/b.c", "tests/"]) == ["src/a.c"]


def test_negated_exclude(tmp_path: Path) -> None:
    tree(tmp_path, "a.c", "b.c", {"notrig.toml": "extend-exclude = ['*.c', '!b.c']\n"})
    assert found() == ["b.c"]


def test_exclude_with_double_star(tmp_path: Path) -> None:
    tree(
        tmp_path,
        "x/gen/a.c",
        "y/z/gen/b.c",
        "gen.c",
        {"notrig.toml": "extend-exclude = ['**/gen/']\n"},
    )
    assert found() == ["gen.c"]


# --- .gitignore ----------------------------------------------------------------------------------


def test_gitignore_in_walked_directories(tmp_path: Path) -> None:
    tree(tmp_path, "a.c", "b.c", "out/c.c", "sub/d.c", "sub/e.c", "sub/deep/f.c")
    tree(tmp_path, {".gitignore": "b.c\nout/\n"}, {"sub/.gitignore": "e.c\n/deep\n"})
    assert found() == ["a.c", "sub/d.c"]


def test_deeper_gitignore_reincludes(tmp_path: Path) -> None:
    tree(tmp_path, "a.gen.c", "sub/b.gen.c", "sub/c.gen.c")
    tree(tmp_path, {".gitignore": "*.gen.c\n"}, {"sub/.gitignore": "!b.gen.c\n"})
    assert found() == ["sub/b.gen.c"]


def test_gitignore_anchored_to_its_directory(tmp_path: Path) -> None:
    tree(tmp_path, "sub/x/a.c", "x/b.c", {"sub/.gitignore": "/x/\n"})
    assert found() == ["x/b.c"]


def test_gitignore_directory_only_pattern(tmp_path: Path) -> None:
    tree(tmp_path, "cache.c", "keep/cache/x.c", {".gitignore": "cache/\n"})
    assert found() == ["cache.c"]


def test_respect_gitignore_false(tmp_path: Path) -> None:
    tree(
        tmp_path,
        "a.c",
        "b.c",
        {".gitignore": "b.c\n"},
        {"notrig.toml": "respect-gitignore = false\n"},
    )
    assert found() == ["a.c", "b.c"]


def test_explicit_ignored_file_is_checked(tmp_path: Path) -> None:
    tree(tmp_path, "b.c", {".gitignore": "b.c\n"})
    assert found() == []
    assert found("b.c") == ["b.c"]


def test_parent_gitignores_up_to_repository_root(tmp_path: Path) -> None:
    tree(tmp_path, "repo/src/a.c", "repo/src/skip.c", "repo/src/lib/x.c", "repo/src/lib/y.c")
    (tmp_path / "repo" / ".git").mkdir()
    tree(tmp_path, {"repo/.gitignore": "skip.c\n/src/lib/y.c\n"}, {"repo/src/.gitignore": "x.c\n"})
    # Above the repository: never read.
    tree(tmp_path, {".gitignore": "a.c\n"})
    assert found("repo/src/lib") == []
    assert found("repo/src") == ["repo/src/a.c"]


def test_parent_gitignore_ignored_directory_given_explicitly(tmp_path: Path) -> None:
    tree(tmp_path, "repo/out/a.c", "repo/out/b.o.c", {"repo/.gitignore": "out/\n*.o.c\n"})
    (tmp_path / "repo" / ".git").mkdir()
    assert found("repo") == []
    # The user asked for out/: walked, with the patterns that match inside it still in force.
    assert found("repo/out") == ["repo/out/a.c"]


def test_no_parent_gitignores_outside_a_repository(tmp_path: Path) -> None:
    tree(tmp_path, "sub/a.c", {".gitignore": "a.c\n"})
    assert found("sub") == ["sub/a.c"]
    assert found(".") == []


def test_git_info_exclude(tmp_path: Path) -> None:
    tree(tmp_path, "a.c", "b.c", "sub/c.c", "sub/d.c", {".git/info/exclude": "b.c\nc.c\nd.c\n"})
    tree(tmp_path, {"sub/.gitignore": "!d.c\n"})
    assert found() == ["a.c", "sub/d.c"]
    assert found("sub") == ["sub/d.c"]


def test_nested_repository_starts_afresh(tmp_path: Path) -> None:
    tree(tmp_path, "a.c", "vendor/lib/a.c", {".gitignore": "a.c\n"})
    (tmp_path / ".git").mkdir()
    (tmp_path / "vendor" / "lib" / ".git").write_text("gitdir: elsewhere\n")  # a submodule
    assert found() == ["vendor/lib/a.c"]


def test_gitignore_cannot_be_read(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    tree(tmp_path, "a.c", "b.c", {".gitignore": "b.c\n"})
    real_open = open

    def refusing_open(path, *args, **kwargs):
        if str(path).endswith(".gitignore"):
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr("builtins.open", refusing_open)
    assert errors() == [(".gitignore", "Permission denied")]
    assert [str(r.path) for r in run() if isinstance(r, SourceFile)] == ["a.c", "b.c"]


# --- links, duplicates, errors -------------------------------------------------------------------


def test_symlinked_directory_is_not_followed(tmp_path: Path) -> None:
    tree(tmp_path, "src/a.c")
    (tmp_path / "src" / "loop").symlink_to(tmp_path / "src")
    (tmp_path / "alias").symlink_to(tmp_path / "src")
    assert found() == ["src/a.c"]
    # Named on the command line, a link to a directory is followed (once: no loop).
    assert found("alias") == ["alias/a.c"]


def test_symlink_loop_and_broken_link(tmp_path: Path) -> None:
    tree(tmp_path, "a.c")
    (tmp_path / "loop.c").symlink_to(tmp_path / "loop.c")
    (tmp_path / "broken.c").symlink_to(tmp_path / "nowhere.c")
    # Inside a walk they are reported (they look like sources), and the walk goes on ...
    assert sorted(errors()) == [("broken.c", "No such file or directory"),
                                ("loop.c", "Too many levels of symbolic links")]
    assert [str(r.path) for r in run() if isinstance(r, SourceFile)] == ["a.c"]
    # ... and named explicitly they are errors too.
    assert errors("loop.c", "broken.c") == [
        ("loop.c", "Too many levels of symbolic links"),
        ("broken.c", "No such file or directory"),
    ]


def test_symlinked_file_is_followed_once(tmp_path: Path) -> None:
    tree(tmp_path, "real/a.c", "other/x.txt")
    (tmp_path / "other" / "link.c").symlink_to(tmp_path / "real" / "a.c")
    (tmp_path / "other" / "to_text.c").symlink_to(tmp_path / "other" / "x.txt")
    # link.c is the same file as real/a.c: checked once, under the name met first.
    assert found("other") == ["other/link.c", "other/to_text.c"]
    assert found() == ["other/link.c", "other/to_text.c"]
    assert found("real", "other") == ["real/a.c", "other/to_text.c"]


def test_duplicates_are_yielded_once(tmp_path: Path) -> None:
    tree(tmp_path, "src/a.c", "src/b.c")
    assert found("src/a.c", "src/a.c", "./src/a.c") == ["src/a.c"]
    assert found("src", "src/a.c", ".", str(tmp_path / "src" / "b.c")) == ["src/a.c", "src/b.c"]


def test_unreadable_directory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    tree(tmp_path, "a/x.c", "b/y.c", "c/z.c")
    real_scandir = os.scandir
    locked = str(tmp_path / "b")

    def scandir(path):
        if os.fspath(path) == locked:
            raise PermissionError(13, "Permission denied", locked)
        return real_scandir(path)

    monkeypatch.setattr(os, "scandir", scandir)
    results = [(str(r.path), getattr(r, "message", None)) for r in run()]
    assert results == [("a/x.c", None), ("b", "Permission denied"), ("c/z.c", None)]


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any directory")
def test_unreadable_directory_for_real(tmp_path: Path) -> None:
    tree(tmp_path, "a/x.c", "b/y.c")
    (tmp_path / "b").chmod(0)
    try:
        assert errors() == [("b", "Permission denied")]
    finally:
        (tmp_path / "b").chmod(0o755)


def test_not_a_regular_file(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "pipe.c")
    assert errors("pipe.c") == [("pipe.c", "Not a regular file")]
    assert run() == []


def test_paths_are_processed_in_the_order_given(tmp_path: Path) -> None:
    tree(tmp_path, "a/x.c", "b/y.c")
    assert found("b", "a") == ["b/y.c", "a/x.c"]


def test_is_lazy(tmp_path: Path) -> None:
    tree(tmp_path, "a.c", "b.c")
    results = discover(["."], SettingsResolver(KNOWN))
    first = next(results)
    assert isinstance(first, SourceFile) and str(first.path) == "a.c"


def test_force_exclude_does_not_judge_the_working_directory_itself(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    tree(tmp_path, "dist/a.c")
    monkeypatch.chdir(tmp_path / "dist")
    # No config: patterns are relative to the working directory, which no pattern can name.
    assert found(".", force_exclude=True, extra_exclude=["dist"]) == ["a.c"]


def test_forced_config_exclusions_are_relative_to_it(tmp_path: Path) -> None:
    tree(
        tmp_path, "src/gen/a.c", "src/b.c", "src/c.skip.c", {"src/notrig.toml": "exclude = ['x']\n"}
    )
    forced = tmp_path / "conf" / "custom.toml"
    tree(tmp_path, {"conf/custom.toml": "extend-exclude = ['/gen', 'src/b.c', '*.skip.c']\n"})
    resolver = SettingsResolver(KNOWN, cli_config=forced)
    # The forced file lies outside the walked tree: only its name patterns can match there.
    assert found("src", resolver=resolver) == ["src/b.c", "src/gen/a.c"]
    assert all(r.settings.source == forced for r in run("src", resolver=resolver))
