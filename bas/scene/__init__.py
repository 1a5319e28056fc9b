"""Scene files: YAML -> validated plain data -> a session run through the interface."""

from bas.scene.build import LoadedScene, load_scene, scene_from_located
from bas.scene.model import Scene
from bas.scene.session import Session
from bas.yamlfile import Located, SceneError, load_located

__all__ = [
    "SceneError",
    "Located",
    "load_located",
    "LoadedScene",
    "Session",
    "load_scene",
    "scene_from_located",
    "Scene",
    "json_schema",
]


def json_schema() -> dict:
    """The JSON Schema of scene files, generated from the same pydantic definitions."""
    schema = Scene.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "bas scene file"
    return schema
