"""JobFile: a slabfarm job file (TOML, docs/render-settings.md) read for submitting, with the
rules of core/settings/src/render_job.cpp: the top-level keys (scene, output, demo, workers,
render, shader, shader_path), each `[render]` value's TOML type checked against the settings
table's (render_setting_types.py) and turned into the text its parser takes, `[[shader]]`
tables (name, params), and relative paths (scene, output, a shader given as a path) resolved
against the job file's folder — the current folder for a job given as text.

The values themselves (ranges, names) are checked by the master with the C++ table's parsers,
as for the CLI's submits: the settings travel as (key, text) pairs in file order, applied over
the defaults (JobSettings, docs/protocol.md "Job settings"). Errors are FarmError, one line
naming the file and the key: "shot.toml: render.subpixels = "4": must be an integer".
Plain values; pure functions (read_job reads one file); thread-safe.
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

from .errors import FarmError
from .render_setting_types import (INTEGER, NUMBER, RENDER_SETTING_TYPES, SIZE_PARTS, STRING, STRING_OR_INTEGER,
                                   STRING_OR_STRINGS)

MAX_JOB_BYTES = 1 << 20


@dataclass
class ShaderUse:
    name: str                                  # a name, or a path resolved against the job's folder
    params: list[tuple[str, str]] = field(default_factory=list)


@dataclass
class JobFile:
    name: str                                  # for messages: the path, or "job" for text
    scene: Optional[str] = None                # resolved; None: none given
    demo: bool = False
    output: Optional[str] = None               # resolved; None: none given
    settings: list[tuple[str, str]] = field(default_factory=list)  # [render] as text, in file order
    shaders: list[ShaderUse] = field(default_factory=list)


def _shortest(value: float) -> str:
    """std::to_chars' shortest text of a double for finite values ("0.5", "24", "1e-05")."""
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    text = repr(value)
    return text[:-2] if text.endswith(".0") else text


def _value_text(value) -> str:
    """A TOML value as a job file writes it, for messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        text = _shortest(value)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(value, str):
        return '"' + "".join(c if ord(c) >= 0x20 and c not in '"\\' else f"\\u{ord(c):04X}" for c in value) + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_value_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{...}"
    return "a date/time"


def _list_text(values: list) -> str:
    if not values:
        return "none"  # [] asks for no layers
    for v in values:
        if not isinstance(v, str):
            raise ValueError("must be a string or an array of strings")
        if "," in v or not v.strip(" \t"):
            raise ValueError(f"element {_value_text(v)} is not a layer name")
    return ",".join(values)


def _setting_text(value, kind: str) -> str:
    """The value's text for its row's parser, or ValueError(why its type is wrong)."""
    is_int = isinstance(value, int) and not isinstance(value, bool)
    if kind == INTEGER and is_int:
        return str(value)
    if kind == NUMBER and (is_int or isinstance(value, float)):
        return str(value) if is_int else _shortest(value)
    if kind in (STRING, STRING_OR_INTEGER, STRING_OR_STRINGS) and isinstance(value, str):
        return value
    if kind == STRING_OR_INTEGER and is_int:
        return str(value)
    if kind == STRING_OR_STRINGS and isinstance(value, list):
        return _list_text(value)
    raise ValueError({INTEGER: "must be an integer", NUMBER: "must be a number", STRING: "must be a string",
                      STRING_OR_INTEGER: 'must be a string such as "1-24" or an integer',
                      STRING_OR_STRINGS: "must be a string or an array of strings"}[kind])


def _resolved(base: str, path: str) -> str:
    return path if os.path.isabs(path) or not base else os.path.join(base, path)


def _shader_is_path(name: str) -> bool:
    return "/" in name or name.endswith(".so")


class _Reader:
    def __init__(self, name: str, base: str):
        self.job = JobFile(name)
        self.base = base

    def fail(self, message: str) -> FarmError:
        return FarmError(f"{self.job.name}: {message}")

    def bad_value(self, key: str, value, why: str) -> FarmError:
        return self.fail(f"{key} = {_value_text(value)}: {why}")

    def render_table(self, table: dict) -> None:
        given = set()
        for key, value in table.items():
            dotted = "render." + key
            kind = RENDER_SETTING_TYPES.get(key)
            if kind is None:
                raise self.fail(f"unknown key {dotted}")
            try:
                text = _setting_text(value, kind)
            except ValueError as e:
                raise self.bad_value(dotted, value, str(e)) from None
            if key == "size" and given & set(SIZE_PARTS):
                raise self.bad_value(dotted, value, "render.width/height already set; give size or width and height")
            if key in SIZE_PARTS and "size" in given:
                raise self.bad_value(dotted, value, "render.size already sets it; give size or width and height")
            given.add(key)
            self.job.settings.append((key, text))

    def shader_table(self, table: dict) -> None:
        use = ShaderUse("")
        for key, value in table.items():
            if key == "name":
                if not isinstance(value, str) or not value:
                    raise self.bad_value("shader.name", value, "must be a shader name or path")
                if ":" in value:
                    raise self.bad_value("shader.name", value,
                                         "must not contain ':' (a shader's parameters go in params = { ... })")
                use.name = _resolved(self.base, value) if _shader_is_path(value) else value
            elif key == "params":
                if not isinstance(value, dict):
                    raise self.bad_value("shader.params", value, "must be a table (params = { key = value })")
                for pname, pvalue in value.items():
                    where = "shader.params." + pname
                    if isinstance(pvalue, (str, bool, int, float)):
                        text = pvalue if isinstance(pvalue, str) else _value_text(pvalue)
                    else:
                        raise self.bad_value(where, pvalue, "must be a string, number or true/false")
                    if "," in text or any(c in pname for c in ",=:"):
                        raise self.bad_value(where, pvalue, "keys and values must not contain ',' (nor keys '=' or ':')")
                    use.params.append((pname, text))
            else:
                raise self.fail(f"unknown key shader.{key} (a [[shader]] has name and params)")
        if not use.name:
            raise self.fail("[[shader]] without name")
        self.job.shaders.append(use)

    def read(self, text: str) -> JobFile:
        try:
            root = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise self.fail(str(e)) from None
        job = self.job
        for key, value in root.items():
            if key in ("scene", "output"):
                if not isinstance(value, str):
                    raise self.bad_value(key, value, "must be a string")
                if not value:
                    raise self.bad_value(key, value, "must not be empty")
                setattr(job, key, _resolved(self.base, value))
            elif key == "demo":
                if not isinstance(value, bool):
                    raise self.bad_value(key, value, "must be true or false")
                job.demo = value
            elif key == "workers":
                if not isinstance(value, int) or isinstance(value, bool):
                    raise self.bad_value(key, value, "must be an integer")
                if not 0 <= value <= 2**31 - 1:
                    raise self.bad_value(key, value, "must be 0 or more (0: this process)")
            elif key == "render":
                if not isinstance(value, dict):
                    raise self.bad_value(key, value, "must be a table ([render])")
                self.render_table(value)
            elif key == "shader":
                if not isinstance(value, list) or not all(isinstance(t, dict) for t in value):
                    raise self.fail('shader must be [[shader]] tables (name = "glow", params = {...})')
                for table in value:
                    self.shader_table(table)
            elif key == "shader_path":
                # Searched by a local render only: the farm's hosts search their own folders.
                if not isinstance(value, list):
                    raise self.bad_value(key, value, "must be a list of folders")
                for folder in value:
                    if not isinstance(folder, str) or not folder:
                        raise self.bad_value(key, folder, "must be a folder name")
            elif key in RENDER_SETTING_TYPES:
                raise self.fail(f"unknown key {key} (render settings go in the [render] table)")
            else:
                raise self.fail(f"unknown key {key}")
        if job.scene is not None and job.demo:
            raise self.fail("scene and demo = true both set; give one")
        return job


def read_job(job: Union[str, os.PathLike]) -> JobFile:
    """A job file's path (a PathLike, or a str naming a file) or the job's TOML text (a str with
    a newline or an `=` that names no file)."""
    looks_like_text = isinstance(job, str) and ("\n" in job or ("=" in job and not os.path.exists(job)))
    if not looks_like_text:
        path = Path(job)
        if path.is_dir():
            raise FarmError(f"{path}: is a folder")
        try:
            with open(path, "rb") as f:
                data = f.read(MAX_JOB_BYTES + 1)
        except OSError as e:
            raise FarmError(f"{path}: cannot open: {e.strerror}") from None
        if len(data) > MAX_JOB_BYTES:
            raise FarmError(f"{path}: larger than 1 MiB: not a job file")
        return _Reader(str(path), os.path.dirname(str(path))).read(data.decode("utf-8", "replace"))
    return _Reader("job", "").read(job)
