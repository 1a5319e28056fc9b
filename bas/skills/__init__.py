"""The Motion Library: the skill language, the procedural table and the shipped procedures."""

from bas.skills import (
    gestures,  # noqa: F401  (registers the procedures)
    holding,  # noqa: F401  (registers pick_up, put_down, give, receive)
    reach,  # noqa: F401  (registers reach)
    walking,  # noqa: F401  (registers the walking procedures)
)
from bas.skills.language import SkillDefinition, SkillSyntaxError, parse_skills
from bas.skills.library import SKILL_DIR, ChoiceError, SkillLibrary, convert_args
from bas.skills.registry import PROCEDURES, OneOf, procedure

__all__ = [
    "SkillDefinition",
    "SkillSyntaxError",
    "parse_skills",
    "SkillLibrary",
    "SKILL_DIR",
    "PROCEDURES",
    "procedure",
    "convert_args",
    "ChoiceError",
    "OneOf",
]
