"""Configuration: finding the closest file, validating it, selecting rules, per-file ignores."""

from __future__ import annotations

from pathlib import Path

import pytest
from notrig.linter.config import (
    DEFAULT_EXCLUDE,
    ConfigError,
    Settings,
    SettingsResolver,
    find_config,
    is_anchored,
    is_ignored,
    load_settings,
    per_file_ignored,
    select_codes,
)

KNOWN = ("NT101", "NT102", "NT103", "NT201", "NT401", "NT901")
DEFAULT = frozenset({"NT101", "NT102", "NT103", "NT201", "NT401"})  # NT901 is opt-in


@pytest.fixture(autouse=True)
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # Messages name config files relative to the working directory.
    monkeypatch.chdir(tmp_path)


def write(path: Path, text: str = "") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def load(tmp_path: Path, text: str, name: str = "notrig.toml", **kwargs) -> Settings:
    return load_settings(write(tmp_path / name, text), KNOWN, **kwargs)


def config_error(tmp_path: Path, text: str, name: str = "notrig.toml", **kwargs) -> str:
    with pytest.raises(ConfigError) as caught:
        load(tmp_path, text, name, **kwargs)
    return str(caught.value)


# --- finding the file ----------------------------------------------------------------------------


def test_find_config_none(tmp_path: Path) -> None:
    assert find_config(tmp_path) is None


def test_find_config_walks_up(tmp_path: Path) -> None:
    config = write(tmp_path / "notrig.toml")
    deep = tmp_path / "a" / "b"
    deep.mkdir(parents=True)
    assert find_config(deep) == config


def test_closest_config_wins(tmp_path: Path) -> None:
    write(tmp_path / "notrig.toml")
    inner = write(tmp_path / "a" / "pyproject.toml", "[tool.notrig]\n")
    assert find_config(tmp_path / "a") == inner


def test_notrig_toml_beats_pyproject(tmp_path: Path) -> None:
    write(tmp_path / "pyproject.toml", "[tool.notrig]\nselect = ['NT1']\n")
    config = write(tmp_path / "notrig.toml")
    assert find_config(tmp_path) == config


def test_pyproject_without_table_is_skipped(tmp_path: Path) -> None:
    outer = write(tmp_path / "pyproject.toml", "[tool.notrig]\n")
    write(tmp_path / "a" / "pyproject.toml", "[project]\nname = 'x'\n[tool.black]\n")
    assert find_config(tmp_path / "a") == outer


def test_invalid_pyproject_on_the_way_up_is_an_error(tmp_path: Path) -> None:
    write(tmp_path / "pyproject.toml", "[tool.notrig\n")
    with pytest.raises(ConfigError, match="invalid TOML"):
        find_config(tmp_path)


# --- loading -------------------------------------------------------------------------------------


def test_every_key(tmp_path: Path) -> None:
    settings = load(
        tmp_path,
        """
select = ["NT1", "NT201"]
ignore = ["NT102"]
extend-select = ["NT901"]
exclude = ["third_party/"]
extend-exclude = ["*.gen.c"]
unsafe-fixes = true
respect-gitignore = false
max-file-size = 1000

[per-file-ignores]
"tests/**" = ["NT1"]
"legacy.c" = ["NT401"]

[extensions]
shader = "glsl"
".FX2" = "hlsl"
""",
    )
    assert settings.select == ("NT1", "NT201")
    assert settings.ignore == ("NT102",)
    assert settings.extend_select == ("NT901",)
    assert settings.exclude == ("third_party/",)
    assert settings.extend_exclude == ("*.gen.c",)
    assert settings.exclusions() == ("third_party/", "*.gen.c")
    assert settings.unsafe_fixes is True
    assert settings.respect_gitignore is False
    assert settings.max_file_size == 1000
    assert settings.per_file_ignores == (("tests/**", ("NT1",)), ("legacy.c", ("NT401",)))
    assert settings.extensions == ((".shader", "glsl"), (".fx2", "hlsl"))
    assert settings.root == tmp_path
    assert settings.source == tmp_path / "notrig.toml"


def test_defaults(tmp_path: Path) -> None:
    settings = load(tmp_path, "")
    assert settings == Settings(root=tmp_path, source=tmp_path / "notrig.toml")
    assert settings.select is None and settings.exclude is None and settings.unsafe_fixes is None
    assert settings.respect_gitignore is True
    assert settings.exclusions() == DEFAULT_EXCLUDE
    assert ".git" in DEFAULT_EXCLUDE and "node_modules" in DEFAULT_EXCLUDE
    assert "build" not in DEFAULT_EXCLUDE  # C projects keep sources in build-like directories


def test_pyproject_table(tmp_path: Path) -> None:
    settings = load(tmp_path, "[tool.notrig]\nignore = ['NT4']\n", name="pyproject.toml")
    assert settings.ignore == ("NT4",)
    assert settings.source == tmp_path / "pyproject.toml"


def test_pyproject_without_table_loads_defaults(tmp_path: Path) -> None:
    settings = load(tmp_path, "[tool.black]\nline-length = 99\n", name="pyproject.toml")
    assert settings == Settings(root=tmp_path, source=tmp_path / "pyproject.toml")


def test_notrig_toml_reads_top_level_only(tmp_path: Path) -> None:
    message = config_error(tmp_path, "[tool.notrig]\nselect = ['NT1']\n")
    assert "unknown key 'tool'" in message


def test_settings_are_hashable(tmp_path: Path) -> None:
    settings = load(tmp_path, "select = ['NT1']\n[per-file-ignores]\n'a.c' = ['NT1']\n")
    assert hash(settings) == hash(settings)


# --- validation ----------------------------------------------------------------------------------


def test_unknown_key_suggests(tmp_path: Path) -> None:
    assert config_error(tmp_path, "selekt = ['NT1']\n") == (
        "notrig.toml: unknown key 'selekt' (did you mean 'select'?)"
    )


def test_snake_case_key_suggests_kebab_case(tmp_path: Path) -> None:
    assert "(did you mean 'extend-select'?)" in config_error(tmp_path, "extend_select = []\n")


def test_unknown_key_without_suggestion(tmp_path: Path) -> None:
    assert config_error(tmp_path, "zzz = 1\n") == "notrig.toml: unknown key 'zzz'"


def test_error_names_the_file_relative_to_cwd(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    message = config_error(tmp_path / "sub", "selekt = []\n")
    assert message.startswith("sub/notrig.toml: ")


def test_error_in_pyproject_names_it(tmp_path: Path) -> None:
    message = config_error(tmp_path, "[tool.notrig]\nselect = 'NT1'\n", name="pyproject.toml")
    assert "pyproject.toml: 'select' must be a list of strings" in message


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("select = 'NT1'", "'select' must be a list of strings"),
        ("ignore = [1]", "'ignore' must be a list of strings"),
        ("unsafe-fixes = 'yes'", "'unsafe-fixes' must be true or false, not a string"),
        ("respect-gitignore = 1", "'respect-gitignore' must be true or false, not an integer"),
        ("max-file-size = true", "'max-file-size' must be a positive integer"),
        ("max-file-size = -5", "'max-file-size' must be a positive integer"),
        ("extensions = ['glsl']", "'extensions' must be a table"),
        ("per-file-ignores = ['a']", "'per-file-ignores' must be a table"),
        ("exclude = 'build'", "'exclude' must be a list of strings"),
    ],
)
def test_wrong_types(tmp_path: Path, text: str, expected: str) -> None:
    assert expected in config_error(tmp_path, text + "\n")


def test_unknown_code(tmp_path: Path) -> None:
    assert config_error(tmp_path, "ignore = ['XY1']\n") == (
        "notrig.toml: 'ignore': unknown rule code or prefix 'XY1'"
    )
    assert "'NT999' (did you mean 'NT901'?)" in config_error(tmp_path, "ignore = ['NT999']\n")


def test_unknown_code_suggests_case(tmp_path: Path) -> None:
    assert "(did you mean 'NT101'?)" in config_error(tmp_path, "select = ['nt101']\n")


def test_unknown_code_in_per_file_ignores(tmp_path: Path) -> None:
    message = config_error(tmp_path, "[per-file-ignores]\n'a.c' = ['XX1']\n")
    assert "per-file-ignores" in message and "'XX1'" in message


@pytest.mark.parametrize("selector", ["N", "NT", "NT1", "NT10", "NT101"])
def test_prefixes_are_valid(tmp_path: Path, selector: str) -> None:
    assert load(tmp_path, f"select = ['{selector}']\n").select == (selector,)


def test_empty_selector_is_invalid(tmp_path: Path) -> None:
    assert "unknown rule code or prefix ''" in config_error(tmp_path, "select = ['']\n")


def test_unknown_language(tmp_path: Path) -> None:
    message = config_error(tmp_path, "[extensions]\nshader = 'gls'\n")
    assert message.startswith("notrig.toml: 'extensions.shader': unknown language 'gls'")
    assert "did you mean 'glsl'?" in message and "known: c, cpp, cuda, glsl, hlsl" in message


def test_empty_extension(tmp_path: Path) -> None:
    assert "empty extension" in config_error(tmp_path, "[extensions]\n'.' = 'c'\n")


def test_invalid_toml(tmp_path: Path) -> None:
    message = config_error(tmp_path, "select = [\n")
    assert message.startswith("notrig.toml: invalid TOML: ")


def test_tool_notrig_must_be_a_table(tmp_path: Path) -> None:
    message = config_error(tmp_path, "[tool]\nnotrig = 3\n", name="pyproject.toml")
    assert "[tool.notrig] must be a table" in message


# --- rule options --------------------------------------------------------------------------------

OPTIONS = {"max-angle-steps": int, "tolerance": float, "helpers": list, "strict": bool}


def test_rule_options_are_accepted(tmp_path: Path) -> None:
    settings = load(
        tmp_path,
        "max-angle-steps = 4\ntolerance = 1\nhelpers = ['a', 'b']\nstrict = false\n",
        known_rule_options=OPTIONS,
    )
    options = dict(settings.rule_options)
    assert options == {
        "max-angle-steps": 4,
        "tolerance": 1.0,
        "helpers": ("a", "b"),
        "strict": False,
    }
    assert isinstance(options["tolerance"], float)
    assert settings.option("strict") is False
    assert settings.option("missing", 7) == 7


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("max-angle-steps = 'four'", "'max-angle-steps' must be an integer, not a string"),
        ("max-angle-steps = true", "'max-angle-steps' must be an integer, not a boolean"),
        ("strict = 1", "'strict' must be true or false, not an integer"),
        ("helpers = 'a'", "'helpers' must be an array, not a string"),
    ],
)
def test_rule_option_types(tmp_path: Path, text: str, expected: str) -> None:
    assert expected in config_error(tmp_path, text + "\n", known_rule_options=OPTIONS)


def test_rule_option_unknown_without_declaration(tmp_path: Path) -> None:
    message = config_error(tmp_path, "max-angle-step = 4\n", known_rule_options=OPTIONS)
    assert "(did you mean 'max-angle-steps'?)" in message


# --- the resolver --------------------------------------------------------------------------------


def test_resolver_without_config(tmp_path: Path) -> None:
    assert SettingsResolver(KNOWN).for_path(tmp_path / "a.c") == Settings()


def test_resolver_closest_wins(tmp_path: Path) -> None:
    write(tmp_path / "notrig.toml", "select = ['NT1']\n")
    write(tmp_path / "shaders" / "pyproject.toml", "[tool.notrig]\nselect = ['NT2']\n")
    write(tmp_path / "shaders" / "deep" / "x.glsl")
    write(tmp_path / "src" / "x.c")
    resolver = SettingsResolver(KNOWN)
    assert resolver.for_path(tmp_path / "src" / "x.c").select == ("NT1",)
    deep = resolver.for_path(tmp_path / "shaders" / "deep" / "x.glsl")
    assert deep.select == ("NT2",)
    assert deep.root == tmp_path / "shaders"
    # A directory answers for itself, not for its parent.
    assert resolver.for_path(tmp_path / "shaders").select == ("NT2",)


def test_resolver_caches_one_settings_per_file(tmp_path: Path) -> None:
    write(tmp_path / "notrig.toml", "select = ['NT1']\n")
    (tmp_path / "a" / "b").mkdir(parents=True)
    resolver = SettingsResolver(KNOWN)
    first = resolver.for_directory(tmp_path / "a" / "b")
    (tmp_path / "notrig.toml").write_text("select = ['NT2']\n")  # already read: not read again
    assert resolver.for_directory(tmp_path / "a") is first
    assert resolver.for_directory(tmp_path) is first


def test_resolver_cli_config_forces_one_file(tmp_path: Path) -> None:
    write(tmp_path / "notrig.toml", "select = ['NT1']\n")
    forced = write(tmp_path / "elsewhere" / "custom.toml", "select = ['NT4']\n")
    resolver = SettingsResolver(KNOWN, cli_config=forced)
    assert resolver.for_path(tmp_path / "x.c").select == ("NT4",)
    assert resolver.for_path(tmp_path / "x.c").root == tmp_path / "elsewhere"


def test_resolver_cli_config_errors_at_once(tmp_path: Path) -> None:
    forced = write(tmp_path / "custom.toml", "selekt = []\n")
    with pytest.raises(ConfigError, match="custom.toml: unknown key 'selekt'"):
        SettingsResolver(KNOWN, cli_config=forced)


def test_resolver_passes_rule_options(tmp_path: Path) -> None:
    write(tmp_path / "notrig.toml", "strict = true\n")
    resolver = SettingsResolver(KNOWN, {"strict": bool})
    assert resolver.for_directory(tmp_path).option("strict") is True


# --- rule selection ------------------------------------------------------------------------------


def selected(settings: Settings | None = None, **cli) -> set[str]:
    return set(select_codes(KNOWN, settings or Settings(), default_codes=DEFAULT, **cli))


def test_defaults_when_nothing_is_set() -> None:
    assert selected() == set(DEFAULT)


def test_select_replaces_defaults() -> None:
    assert selected(Settings(select=("NT1",))) == {"NT101", "NT102", "NT103"}


def test_extend_select_adds() -> None:
    assert selected(Settings(extend_select=("NT901",))) == set(DEFAULT) | {"NT901"}


def test_ignore_removes() -> None:
    assert selected(Settings(ignore=("NT1", "NT401"))) == {"NT201"}


def test_more_specific_selector_wins() -> None:
    assert selected(Settings(select=("NT1",), ignore=("NT10",))) == set()
    assert selected(Settings(select=("NT101",), ignore=("NT1",))) == {"NT101"}
    assert selected(Settings(select=("NT1", "NT102"), ignore=("NT10",))) == {"NT102"}


def test_tie_goes_to_ignore() -> None:
    assert selected(Settings(select=("NT1",), ignore=("NT1",))) == set()


def test_off_by_default_rule_needs_a_selector() -> None:
    assert "NT901" not in selected(Settings(select=None))
    assert "NT901" in selected(Settings(select=("NT",)))
    assert "NT901" in selected(Settings(select=("NT901",)))
    assert "NT901" in selected(cli_extend_select=["NT9"])


def test_empty_select_selects_nothing() -> None:
    assert selected(Settings(select=())) == set()
    assert selected(Settings(select=(), extend_select=("NT2",))) == {"NT201"}


def test_cli_select_overrides_config() -> None:
    config = Settings(select=("NT1",), ignore=("NT201",), extend_select=("NT901",))
    # Like ruff, --select starts afresh: the config's select, ignore and extend-select go.
    assert selected(config, cli_select=["NT2"]) == {"NT201"}


def test_cli_ignore_beats_a_more_specific_config_select() -> None:
    # The command line is a later layer: it overrides, specificity is only compared within one.
    assert selected(Settings(select=("NT101",)), cli_ignore=["NT1"]) == set()


def test_cli_extend_select_and_ignore_apply_on_config() -> None:
    config = Settings(select=("NT1",), ignore=("NT103",))
    assert selected(config, cli_extend_select=["NT4"]) == {"NT101", "NT102", "NT401"}
    assert selected(config, cli_ignore=["NT102"]) == {"NT101"}
    # Within the command-line layer, specificity decides again.
    assert selected(config, cli_extend_select=["NT103"], cli_ignore=["NT1"]) == {"NT103"}


def test_cli_empty_select() -> None:
    assert selected(Settings(select=("NT1",)), cli_select=[]) == set()


def test_unknown_cli_selector() -> None:
    with pytest.raises(ConfigError, match=r"--ignore: unknown rule code or prefix 'NT7'"):
        selected(cli_ignore=["NT7"])


def test_unknown_codes_in_defaults_are_dropped() -> None:
    assert select_codes(["NT101"], Settings(), default_codes={"NT101", "GONE"}) == {"NT101"}


# --- per-file ignores ----------------------------------------------------------------------------


def pfi(tmp_path: Path, *entries: tuple[str, tuple[str, ...]]) -> Settings:
    return Settings(per_file_ignores=entries, root=tmp_path)


def test_basename_pattern_matches_anywhere(tmp_path: Path) -> None:
    settings = pfi(tmp_path, ("*_test.c", ("NT1",)))
    assert per_file_ignored(settings, tmp_path / "a" / "b" / "x_test.c") == {"NT1"}
    assert per_file_ignored(settings, tmp_path / "x_test.cpp") == frozenset()


def test_anchored_pattern_is_relative_to_root(tmp_path: Path) -> None:
    settings = pfi(tmp_path, ("src/gen/*.c", ("NT4",)))
    assert per_file_ignored(settings, tmp_path / "src" / "gen" / "a.c") == {"NT4"}
    assert per_file_ignored(settings, tmp_path / "lib" / "src" / "gen" / "a.c") == frozenset()
    # `*` does not cross a slash.
    assert per_file_ignored(settings, tmp_path / "src" / "gen" / "x" / "a.c") == frozenset()


def test_double_star(tmp_path: Path) -> None:
    settings = pfi(tmp_path, ("tests/**/*.glsl", ("NT1",)), ("**/fixtures/*", ("NT2",)))
    assert per_file_ignored(settings, tmp_path / "tests" / "a.glsl") == {"NT1"}
    assert per_file_ignored(settings, tmp_path / "tests" / "a" / "b" / "c.glsl") == {"NT1"}
    assert per_file_ignored(settings, tmp_path / "x" / "fixtures" / "a.c") == {"NT2"}


def test_directory_pattern_covers_its_contents(tmp_path: Path) -> None:
    settings = pfi(tmp_path, ("vendor", ("NT",)), ("third_party/lib/", ("NT1",)))
    assert per_file_ignored(settings, tmp_path / "a" / "vendor" / "b" / "c.c") == {"NT"}
    assert per_file_ignored(settings, tmp_path / "third_party" / "lib" / "x.c") == {"NT1"}


def test_codes_accumulate_over_patterns(tmp_path: Path) -> None:
    settings = pfi(tmp_path, ("*.c", ("NT1",)), ("a.c", ("NT4",)))
    assert per_file_ignored(settings, tmp_path / "a.c") == {"NT1", "NT4"}


def test_negated_pattern(tmp_path: Path) -> None:
    settings = pfi(tmp_path, ("!src/**", ("NT1",)))
    assert per_file_ignored(settings, tmp_path / "tests" / "a.c") == {"NT1"}
    assert per_file_ignored(settings, tmp_path / "src" / "a.c") == frozenset()


def test_outside_root_only_the_name_matches(tmp_path: Path) -> None:
    settings = pfi(
        tmp_path / "project", ("*.h", ("NT1",)), ("src/*.c", ("NT2",)), ("/b.c", ("NT4",))
    )
    assert per_file_ignored(settings, tmp_path / "other" / "a.h") == {"NT1"}
    assert per_file_ignored(settings, tmp_path / "other" / "src" / "a.c") == frozenset()
    assert per_file_ignored(settings, tmp_path / "other" / "b.c") == frozenset()
    assert per_file_ignored(settings, tmp_path / "project" / "b.c") == {"NT4"}


@pytest.mark.parametrize(
    ("pattern", "anchored"),
    [
        ("gen", False),
        ("gen/", False),
        ("**/gen", False),
        ("*.c", False),
        ("!x.c", False),
        ("/gen", True),
        ("src/gen", True),
        ("src/", False),
        ("!/a.c", True),
        ("**/a/b", True),
    ],
)
def test_is_anchored(pattern: str, anchored: bool) -> None:
    assert is_anchored(pattern) is anchored


def test_relative_path_without_root_is_from_cwd(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    settings = Settings(per_file_ignores=(("src/*.c", ("NT1",)),))
    assert per_file_ignored(settings, Path("src/a.c")) == {"NT1"}


def test_per_file_ignores_from_config(tmp_path: Path) -> None:
    settings = load(tmp_path, "[per-file-ignores]\n'legacy/**' = ['NT101', 'NT4']\n")
    ignored = per_file_ignored(settings, tmp_path / "legacy" / "old.c")
    assert is_ignored("NT101", ignored) and is_ignored("NT401", ignored)
    assert not is_ignored("NT102", ignored)


def test_is_ignored() -> None:
    assert is_ignored("NT101", {"NT1"})
    assert is_ignored("NT101", {"NT101"})
    assert not is_ignored("NT101", {"NT102", "NT2"})
    assert not is_ignored("NT101", set())
