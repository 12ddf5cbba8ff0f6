"""CURVE keys for a client (docs/keys.md, docs/python-client.md "Keys"): the files
`slabfarm keygen` writes, read with the rules of farm/src/curve_keys.cpp.

  NAME.pub  one line of 40 Z85 characters; blank lines and `#` comment lines allowed
  NAME.key  `public Z85` and `secret Z85` lines (comments allowed); the public line, when
            given, must be the secret's own

`client_keys(key, master_key)` gives the three Z85 keys a DEALER needs, or None for a plain
connection. `key` is a .key path or a (public, secret) pair of Z85 strings; `master_key` a .pub
path or the master's Z85 public key itself. Both or neither; when neither is given,
SLABFARM_KEY and SLABFARM_MASTER_KEY are used, as the CLI uses them. Errors are FarmError,
one line naming the file and line ("alice.key:3: secret: not a CURVE key (40 characters of
Z85)"). Pure functions of their arguments, the environment and the files; thread-safe.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence, Union

import zmq
from zmq.utils import z85

from .errors import FarmError

Z85_KEY_CHARS = 40
KeyArgument = Union[None, str, os.PathLike, Sequence[str]]


@dataclass(frozen=True)
class ClientKeys:
    public: str         # this client's public key, Z85
    secret: str         # this client's secret key, Z85
    master_public: str  # the master's public key, Z85


def is_z85_key(text: str) -> bool:
    if len(text) != Z85_KEY_CHARS:
        return False
    try:
        return len(z85.decode(text.encode("ascii"))) == 32
    except (ValueError, KeyError, UnicodeEncodeError):
        return False


def _content_lines(path: Path) -> list[tuple[int, str]]:
    """The file's lines that are neither blank nor `#` comments, trimmed, with their numbers."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as e:
        raise FarmError(f"{path}: cannot read: {e.strerror}") from None
    out = []
    for number, line in enumerate(text.split("\n"), start=1):
        if len(line) > 4096:
            raise FarmError(f"{path}:{number}: line too long")
        stripped = line.strip(" \t\r")
        # '#' is a Z85 character: a line that is a whole key is never a comment.
        if not stripped or (stripped.startswith("#") and not is_z85_key(stripped)):
            continue
        out.append((number, stripped))
    return out


def read_public_key_file(path: Path) -> str:
    lines = _content_lines(path)
    if not lines:
        raise FarmError(f"{path}: no key (a 40-character Z85 line)")
    if len(lines) > 1:
        raise FarmError(f"{path}:{lines[1][0]}: one key per .pub file")
    number, text = lines[0]
    if text.startswith("public ") or text.startswith("secret "):
        raise FarmError(f"{path}:{number}: this is a secret key file (.key); give the .pub file")
    if not is_z85_key(text):
        raise FarmError(f"{path}:{number}: not a CURVE public key (40 characters of Z85)")
    return text


def _public_of(secret: str, where: str) -> str:
    try:
        return zmq.curve_public(secret.encode("ascii")).decode("ascii")
    except (zmq.ZMQError, ValueError) as e:
        raise FarmError(f"{where}: cannot derive the public key: {e}") from None


def read_secret_key_file(path: Path) -> tuple[str, str]:
    """(public, secret) from a .key file."""
    found: dict[str, tuple[int, str]] = {}
    for number, text in _content_lines(path):
        name, value = re.match(r"([^ \t]*)[ \t]*(.*)", text).groups()
        if name not in ("public", "secret"):
            raise FarmError(f"{path}:{number}: expected 'public KEY' or 'secret KEY' (is this a .pub file?)")
        if name in found:
            raise FarmError(f"{path}:{number}: {name} given twice")
        if not is_z85_key(value):
            raise FarmError(f"{path}:{number}: {name}: not a CURVE key (40 characters of Z85)")
        found[name] = (number, value)
    if "secret" not in found:
        raise FarmError(f"{path}: no 'secret KEY' line")
    secret = found["secret"][1]
    derived = _public_of(secret, str(path))
    if "public" in found and found["public"][1] != derived:
        raise FarmError(f"{path}:{found['public'][0]}: the public key is not the secret key's own")
    return derived, secret


def _own_pair(key: KeyArgument) -> tuple[str, str]:
    if isinstance(key, (str, os.PathLike)):
        return read_secret_key_file(Path(key))
    pair = list(key)  # a (public, secret) pair of Z85 strings
    if len(pair) != 2 or not all(isinstance(k, str) and is_z85_key(k) for k in pair):
        raise FarmError("key: give a .key file or a (public, secret) pair of 40-character Z85 keys")
    public, secret = pair
    if _public_of(secret, "key") != public:
        raise FarmError("key: the public key is not the secret key's own")
    return public, secret


def _master_public(master_key: Union[str, os.PathLike]) -> str:
    text = os.fspath(master_key)
    if isinstance(master_key, str) and is_z85_key(text) and not Path(text).exists():
        return text
    return read_public_key_file(Path(text))


def client_keys(key: KeyArgument = None, master_key: Optional[Union[str, os.PathLike]] = None) -> Optional[ClientKeys]:
    if key is None and master_key is None:
        key = os.environ.get("SLABFARM_KEY") or None
        master_key = os.environ.get("SLABFARM_MASTER_KEY") or None
    if key is None and master_key is None:
        return None
    if key is None:
        raise FarmError(f"master_key {os.fspath(master_key)} needs key (this client's own key pair)")
    if master_key is None:
        raise FarmError("key needs master_key (the master's .pub file)")
    public, secret = _own_pair(key)
    return ClientKeys(public, secret, _master_public(master_key))
