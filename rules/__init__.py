"""The rules, one class each. The registry below is the public list of codes."""

from __future__ import annotations

from notrig.linter.rule import Rule

from .angles import AngleBetweenAcos, AngleThreshold, AtanOfRatio
from .loops import LoopPhaseTrig
from .pairs import SinCosPair
from .rotations import AxisAngleFromVectors, QuaternionFromVectors
from .rotations2d import EulerFromDirection, RotationFromAtan2
from .round_trips import TrigInverseCofunction, TrigInverseIdentity, TrigMultipleOfInverse, TrigOfAtan2
from .snap import AngleSnap
from .suppressions import UnusedSuppression

RULES: tuple[Rule, ...] = (
    TrigInverseIdentity(),
    TrigInverseCofunction(),
    TrigOfAtan2(),
    TrigMultipleOfInverse(),
    AxisAngleFromVectors(),
    QuaternionFromVectors(),
    RotationFromAtan2(),
    EulerFromDirection(),
    AngleThreshold(),
    AngleBetweenAcos(),
    AtanOfRatio(),
    LoopPhaseTrig(),
    AngleSnap(),
    SinCosPair(),
    UnusedSuppression(),
)

BY_CODE: dict[str, Rule] = {rule.code: rule for rule in RULES}
UNUSED_SUPPRESSION = UnusedSuppression.code
