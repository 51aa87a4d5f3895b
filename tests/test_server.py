"""`notrig server` over stdio, driven by pytest-lsp as a real client: diagnostics on open, change
and save, quick fixes applied to the text, configuration and suppressions honoured, and the
positions in UTF-16 code units."""

from __future__ import annotations

import asyncio
import subprocess
import sys
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

from notrig.linter.server import Positions

SERVER = [sys.executable, "-c", "import sys; from notrig.linter.cli import main; sys.exit(main(['server']))"]
# The emoji is two UTF-16 code units (four UTF-8 bytes) before the finding on its line.
SMELLY = "#include <math.h>\nfloat f(float x) { /* 😀 */ return cosf(acosf(x)); }\n"


@pytest_lsp.fixture(config=ClientServerConfig(server_command=SERVER))
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(types.InitializeParams(capabilities=types.ClientCapabilities()))
    yield
    await lsp_client.shutdown_session()


async def open_document(client: LanguageClient, path: Path, text: str, language: str = "c") -> list[types.Diagnostic]:
    path.write_text(text, encoding="utf-8")
    client.text_document_did_open(types.DidOpenTextDocumentParams(
        types.TextDocumentItem(uri=path.as_uri(), language_id=language, version=1, text=text)))
    return await diagnostics_of(client, path)


async def diagnostics_of(client: LanguageClient, path: Path) -> list[types.Diagnostic]:
    # A server that never publishes fails the test instead of hanging it.
    await asyncio.wait_for(client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS), timeout=60)
    return list(client.diagnostics[path.as_uri()])


async def change_document(client: LanguageClient, path: Path, text: str, version: int) -> list[types.Diagnostic]:
    client.text_document_did_change(types.DidChangeTextDocumentParams(
        types.VersionedTextDocumentIdentifier(uri=path.as_uri(), version=version),
        [types.TextDocumentContentChangeWholeDocument(text=text)]))
    return await diagnostics_of(client, path)


async def code_actions(client: LanguageClient, path: Path, where: types.Range,
                       only: list[str] | None = None) -> list[types.CodeAction]:
    result = await client.text_document_code_action_async(types.CodeActionParams(
        text_document=types.TextDocumentIdentifier(path.as_uri()), range=where,
        context=types.CodeActionContext(diagnostics=[], only=only)))
    return [a for a in result or [] if isinstance(a, types.CodeAction)]


async def actions_for(client: LanguageClient, path: Path, diagnostic: types.Diagnostic) -> list[types.CodeAction]:
    """The quick fixes offered for one diagnostic."""
    return [a for a in await code_actions(client, path, diagnostic.range) if a.kind == types.CodeActionKind.QuickFix]


def offset_of(text: str, position: types.Position) -> int:
    """A UTF-16 LSP position as an index into `text`."""
    line_start = 0
    for _ in range(position.line):
        line_start = text.index("\n", line_start) + 1
    units = 0
    index = line_start
    while units < position.character:
        units += 2 if ord(text[index]) > 0xFFFF else 1
        index += 1
    return index


def apply(text: str, edits: list[types.TextEdit]) -> str:
    """Apply LSP text edits (all relative to the original text), as an editor does."""
    spans = sorted(((offset_of(text, e.range.start), offset_of(text, e.range.end), e.new_text) for e in edits),
                   reverse=True)
    for start, end, new in spans:
        text = text[:start] + new + text[end:]
    return text


@pytest.mark.asyncio
async def test_diagnostics_on_open_with_utf16_ranges(client: LanguageClient, tmp_path: Path) -> None:
    (diagnostic,) = await open_document(client, tmp_path / "a.c", SMELLY)
    line = SMELLY.splitlines()[1]
    column = len(line[: line.index("cosf")].encode("utf-16-le")) // 2  # 37: the emoji counts twice
    assert diagnostic.range == types.Range(types.Position(1, column), types.Position(1, column + len("cosf(acosf(x))")))
    assert diagnostic.code == "NT101"
    assert diagnostic.source == "notrig"
    assert diagnostic.severity == types.DiagnosticSeverity.Warning
    assert diagnostic.code_description is not None
    assert diagnostic.code_description.href.endswith("docs/rules.md#nt101-trig-inverse-identity")
    assert "cosf(acosf(x))" in diagnostic.message


@pytest.mark.asyncio
async def test_quick_fix_edits_the_text(client: LanguageClient, tmp_path: Path) -> None:
    path = tmp_path / "a.c"
    (diagnostic,) = await open_document(client, path, SMELLY)
    (action,) = await actions_for(client, path, diagnostic)
    assert action.title == "Fix NT101 (safe): Replace with `x`"
    assert action.kind == types.CodeActionKind.QuickFix
    assert action.edit is not None and action.edit.changes is not None
    fixed = apply(SMELLY, action.edit.changes[path.as_uri()])
    assert fixed == "#include <math.h>\nfloat f(float x) { /* 😀 */ return x; }\n"
    assert await change_document(client, path, fixed, 2) == []


@pytest.mark.asyncio
async def test_unsafe_fix_says_so_and_a_dead_declaration_goes_with_its_fix(client: LanguageClient,
                                                                           tmp_path: Path) -> None:
    path = tmp_path / "b.c"
    text = ("#include <math.h>\n"
            "double h(double x) { return sin(atan(x)); }\n"
            "float g(float c)\n{\n    float a = acosf(c);\n    return sinf(a);\n}\n")
    diagnostics = await open_document(client, path, text)
    by_line = {d.range.start.line: d for d in diagnostics}
    assert sorted(by_line) == [1, 5] and {d.code for d in diagnostics} == {"NT102"}
    (unsafe,) = await actions_for(client, path, by_line[1])
    assert unsafe.title.startswith("Fix NT102 (unsafe): ")
    assert not unsafe.is_preferred
    (safe,) = await actions_for(client, path, by_line[5])
    assert safe.title.startswith("Fix NT102 (safe): ")
    assert safe.edit is not None and safe.edit.changes is not None
    fixed = apply(text, safe.edit.changes[path.as_uri()])
    assert "acosf" not in fixed and "return sqrtf((1 - c) * (1 + c));" in fixed


@pytest.mark.asyncio
async def test_clean_text_clears_the_diagnostics(client: LanguageClient, tmp_path: Path) -> None:
    path = tmp_path / "c.frag"
    glsl = "float f(float x) { return sin(asin(x)); }\n"
    assert [d.code for d in await open_document(client, path, glsl, "glsl")] == ["NT101"]
    assert await change_document(client, path, "float f(float x) { return x; }\n", 2) == []
    assert [d.code for d in await change_document(client, path, glsl, 3)] == ["NT101"]


@pytest.mark.asyncio
async def test_a_suppressed_line_has_no_diagnostic(client: LanguageClient, tmp_path: Path) -> None:
    text = "#include <math.h>\nfloat f(float x) { return cosf(acosf(x)); } // notrig: ignore[NT101]\n"
    assert await open_document(client, tmp_path / "d.c", text) == []


@pytest.mark.asyncio
async def test_the_closest_configuration_applies_and_is_reread_on_save(client: LanguageClient, tmp_path: Path) -> None:
    project = tmp_path / "project"
    (project / "src").mkdir(parents=True)
    (project / "notrig.toml").write_text('ignore = ["NT101"]\n')
    path = project / "src" / "e.c"
    text = "#include <math.h>\nfloat f(float x) { return cosf(acosf(x)) + sinf(acosf(x)); }\n"
    assert [d.code for d in await open_document(client, path, text)] == ["NT102"]
    (project / "notrig.toml").write_text('[per-file-ignores]\n"src/*.c" = ["NT102"]\n')
    client.text_document_did_save(types.DidSaveTextDocumentParams(types.TextDocumentIdentifier(path.as_uri())))
    assert [d.code for d in await diagnostics_of(client, path)] == ["NT101"]


@pytest.mark.asyncio
async def test_an_unused_suppression_is_greyed_out_and_closing_clears(client: LanguageClient, tmp_path: Path) -> None:
    path = tmp_path / "f.c"
    (diagnostic,) = await open_document(client, path, "float f(float x) { return x; } // notrig: ignore[NT101]\n")
    assert diagnostic.code == "NT900" and list(diagnostic.tags or ()) == [types.DiagnosticTag.Unnecessary]
    client.text_document_did_close(types.DidCloseTextDocumentParams(types.TextDocumentIdentifier(path.as_uri())))
    assert await diagnostics_of(client, path) == []


@pytest.mark.asyncio
async def test_fix_all_does_what_fix_does_on_the_file(client: LanguageClient, tmp_path: Path) -> None:
    path = tmp_path / "g.c"
    text = ("#include <math.h>\n"
            "float f(float x) { return cosf(acosf(x)); }\n"
            "float g(float c)\n{\n    float a = acosf(c);\n    return sinf(a) + sinf(acosf(c) / 2);\n}\n"
            "double h(double x) { return sin(atan(x)); }\n")
    assert len(await open_document(client, path, text)) == 4
    whole = types.Range(types.Position(0, 0), types.Position(0, 0))
    (fix_all,) = await code_actions(client, path, whole, only=[types.CodeActionKind.SourceFixAll])
    assert fix_all.kind == "source.fixAll.notrig" and fix_all.title == "Fix all safe notrig findings"
    assert fix_all.edit is not None and fix_all.edit.changes is not None
    fixed = apply(text, fix_all.edit.changes[path.as_uri()])
    on_disk = tmp_path / "on_disk" / "g.c"
    on_disk.parent.mkdir()
    on_disk.write_text(text)
    subprocess.run([sys.executable, "-c", "import sys; from notrig.linter.cli import main; sys.exit(main(sys.argv[1:]))",
                    "check", "--no-cache", "--fix", "--exit-zero", str(on_disk)], check=True, capture_output=True)
    assert fixed == on_disk.read_text() != text
    assert await code_actions(client, path, whole, only=[types.CodeActionKind.QuickFix]) == []  # none at 0:0
    assert await change_document(client, path, fixed, 2) != []  # the unsafe NT102 is left
    assert await code_actions(client, path, whole, only=[types.CodeActionKind.SourceFixAll]) == []


# --- without a client -----------------------------------------------------------------------------


def test_positions_count_the_negotiated_units() -> None:
    src = "a😀é = acos(x)\nb".encode()
    offset = src.index(b"acos")
    assert Positions(src).position(offset) == types.Position(0, 1 + 2 + 1 + 3)  # the emoji is a surrogate pair
    assert Positions(src, "utf-8").position(offset) == types.Position(0, 1 + 4 + 2 + 3)
    assert Positions(src, "utf-32").position(offset) == types.Position(0, 1 + 1 + 1 + 3)
    assert Positions(src).position(len(src)) == types.Position(1, 1)


def test_server_without_pygls_says_how_to_get_it() -> None:
    hide = "import sys; sys.modules['pygls'] = None; from notrig.linter.cli import main; sys.exit(main(['server']))"
    proc = subprocess.run([sys.executable, "-c", hide], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "pip install 'notrig[lsp]'" in proc.stderr and "Traceback" not in proc.stderr
