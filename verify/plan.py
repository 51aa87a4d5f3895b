"""What is verified: every (pattern, template) of every rule, read from the rules themselves.

A rule's rewrites are the single statement of what it does (rules/*.py `rewrites`, and
NT103's `vectors`); the harness enumerates them here, so a new rewrite is measured the moment
it is written, and a rewrite without figures in rules/measured.json fails
tests/test_verify_coverage.py: a rule without its verification does not ship.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

from notrig.rules import RULES

from .expressions import Expression
from .sampling import domain_of


@dataclass(frozen=True)
class Item:
    rule: str
    pattern: str
    template: str
    applicability: str  # "safe" / "unsafe" / "display-only"
    reason: str
    less_accurate: str  # the rule's stated exception, "" when the rewrite must be at least as accurate

    @property
    def key(self) -> tuple[str, str, str]:
        return (self.rule, self.pattern, self.template)

    @property
    def domain(self) -> str:
        return domain_of(Expression.parse(self.pattern))


def items() -> Iterator[Item]:
    for rule in RULES:
        for rewrite in tuple(getattr(rule, "rewrites", ())) + tuple(getattr(rule, "vectors", ())):
            for form in rewrite.forms():
                yield Item(rule.code, rewrite.pattern, form.source, form.applicability.value, form.reason,
                           rewrite.less_accurate)


@dataclass(frozen=True)
class Claim:
    """A figure the catalog states about a form notrig deliberately does not write."""

    pattern: str
    template: str
    float32_max: float
    float64_max: float | None
    says: str


# ../shared/catalog.md, "Measured pitfalls": the forms the rewrites avoid, measured like them.
REJECTED = (
    Claim("sin(acos($x))", "sqrt(1 - $x * $x)", 512, 1.7e7,
          "`sqrt(1-x*x)` loses up to 512 ulp near |x| = 1 (1.7e7 ulp in f64)"),
    Claim("cos(2 * atan($x))", "(1 - $x * $x) / (1 + $x * $x)", 2.0e3, None,
          "`(1-x*x)/(1+x*x)` loses about 2.0e3 ulp (f32) near |x| = 1 (issue 2's note)"),
)
