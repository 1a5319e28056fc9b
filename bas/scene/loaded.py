"""A validated scene: what loading gives and checks and the session runner read."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from bas.camera import Camera
from bas.errors import SceneError
from bas.scene.model import Scene
from bas.skills import SkillLibrary
from bas.yamlfile import Located

__all__ = ["LoadedScene"]


@dataclass
class LoadedScene:
    """A validated scene: the data, where it came from, and its cameras (views included)."""

    spec: Scene
    path: Path
    located: Located
    name: str
    cameras: dict[str, Camera] = field(default_factory=dict)
    library: SkillLibrary | None = None

    def error(self, path, message, key=False) -> SceneError:
        return self.located.error(path, message, key)
