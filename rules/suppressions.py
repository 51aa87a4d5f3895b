"""NT9: notrig's own housekeeping."""

from __future__ import annotations

from typing import Iterator

from notrig.linter.rule import FileContext, Finding, Rule


class UnusedSuppression(Rule):
    """## What it does
    Reports a `notrig: ignore[...]` comment that suppresses nothing: no finding of the codes
    it names is on its line (or, for a comment alone on its line, on the next line).

    ## Why is this bad?
    A stale suppression hides the next real finding on that line and misleads readers about
    why it is there.

    ## Example
    ```c
    float y = x * 2.0f; // notrig: ignore[NT101]
    ```

    ## Use instead
    ```c
    float y = x * 2.0f;
    ```

    ## Fix safety
    Safe: only the comment (or the unused codes in it) is removed. Codes that are not enabled
    in this run are never reported as unused.
    """

    code = "NT900"
    name = "unused-suppression"
    summary = "a `notrig: ignore` comment that suppresses nothing"
    # No calls: the engine runs this where a file holds the suppression mark `notrig:`.
    needs = ()

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        return iter(())  # the engine's suppression pass reports these (linter/suppress.py)
